# @package _global_
# A quick version of fig_skillhack (a first look, nothing learns yet): tiny budgets, 2 seeds, one
# IMPALA actor of 2 envs (starting NetHack environments is most of a tiny run): FAST=1.
defaults:
  - fig_skillhack
train:
  env_steps: 3000
  checkpoint_every: 20
eval:
  episodes: 10
learner:
  num_actors: 1
  num_envs: 2
hydra:
  sweeper:
    params:
      seed: range(2)
  sweep:
    dir: multirun/fig_skillhack_fast
