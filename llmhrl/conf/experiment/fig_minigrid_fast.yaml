# @package _global_
# A quick version of fig_minigrid (a first look, nothing learns yet): tiny budgets, 2 seeds: FAST=1.
defaults:
  - fig_minigrid
train:
  env_steps: 6000
  checkpoint_every: 20
eval:
  episodes: 10
hydra:
  sweeper:
    params:
      seed: range(2)
  sweep:
    dir: multirun/fig_minigrid_fast
