# @package _global_
# A quick version of fig_uarm (a first look): a tenth of the episode budgets, 3 seeds: FAST=1.
defaults:
  - fig_uarm
eval:
  episodes: 10
hydra:
  sweeper:
    params:
      train.episodes: 10,30
      seed: range(3)
  sweep:
    dir: multirun/fig_uarm_fast
