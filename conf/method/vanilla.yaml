# Vanilla HRL: the same learner with no prior (lambda = 0 throughout, no provider built).
name: vanilla
use_prior: false
lambda_schedule:
  kind: constant
  start: 0.0
  end: 0.0
  end_frac: 1.0
