# @package _global_
# A few-minute version of fig_uarm for a quick look (a tenth of the episode budgets, 3 seeds): FAST=1.
defaults:
  - fig_uarm
eval:
  episodes: 20
hydra:
  sweeper:
    params:
      train.episodes: 10,30
      seed: range(3)
  sweep:
    dir: multirun/fig_uarm_fast
