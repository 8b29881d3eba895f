# MiniGrid, fully observable 13x13 (paper Appendix A.1), with the planner skill library.
name: minigrid
skill_budget: 64      # primitive steps a skill may take before it reports "budget"
max_decisions: 24     # high-level decisions per episode before truncation
