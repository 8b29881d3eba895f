# SayCan without affordances: no learning; at every decision the skill the prior likes best
# (ties broken at random), so it needs the prior provider at deployment. Evaluated only.
defaults:
  - /schema/method@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: saycan
use_prior: true
learns: false
policy: saycan
shaping_reward: 0.0
lambda_schedule:
  kind: constant
  start: 1.0
  end: 1.0
  end_frac: 1.0
