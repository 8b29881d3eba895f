# @package _global_
# A few-minute version of fig_crafter for a quick look (tiny budgets, 2 seeds): FAST=1.
defaults:
  - fig_crafter
train:
  env_steps: 8000
  checkpoint_every: 20
eval:
  episodes: 20
hydra:
  sweeper:
    params:
      seed: range(2)
  sweep:
    dir: multirun/fig_crafter_fast
