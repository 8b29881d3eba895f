"""The uArm block tasks (paper Sec. 4.4): a simulated table with three zones."""
