# Shaped HRL: vanilla HRL plus `shaping_reward` each time a sub-task of the task's plan is
# completed (reward functions: subtasks_done() next to each task in llmhrl/envs/).
defaults:
  - /schema/method@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: shaped
use_prior: false
learns: true
policy: learned
shaping_reward: 0.1
lambda_schedule:
  kind: constant
  start: 0.0
  end: 0.0
  end_frac: 1.0
