# @package _global_
# A few-minute version of fig_skillhack for a quick look (tiny budgets, 2 seeds): FAST=1.
defaults:
  - fig_skillhack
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
    dir: multirun/fig_skillhack_fast
