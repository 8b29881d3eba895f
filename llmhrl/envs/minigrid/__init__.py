"""MiniGrid tasks of the paper (Sec. 4.1, Appendix A.1): UnlockReach, KeyCorridor v0 and v1."""
