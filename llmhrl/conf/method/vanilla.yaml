# Vanilla HRL: the same learner with no prior (lambda = 0 throughout, no provider built;
# the prior group is ignored, though its name still appears in the run directory).
defaults:
  - /schema/method@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: vanilla
use_prior: false
learns: true
policy: learned
shaping_reward: 0.0
lambda_schedule:
  kind: constant
  start: 0.0
  end: 0.0
  end_frac: 1.0
