# @package _global_
# A quick version of fig_crafter (a first look, nothing learns yet): tiny budgets, 2 seeds, 8 envs
# per learner instead of 16 (generating Crafter worlds is most of a tiny run): FAST=1.
defaults:
  - fig_crafter
train:
  env_steps: 3000
  checkpoint_every: 20
learner:
  num_envs: 8
eval:
  episodes: 10
hydra:
  sweeper:
    params:
      seed: range(2)
  sweep:
    dir: multirun/fig_crafter_fast
