# Oracle: no learning. A state machine issues the right sub-task at every decision (the upper
# bound; on KeyCorridor v1 it reads the doors to avoid from the goal text). Evaluated only.
defaults:
  - /schema/method@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: oracle
use_prior: false
learns: false
policy: oracle
shaping_reward: 0.0
lambda_schedule:
  kind: constant
  start: 0.0
  end: 0.0
  end_frac: 1.0
