# KeyCorridor v1: closed rooms, defective keys named only by the goal's "avoid ..." list.
defaults:
  - /schema/task/key_corridor_v1@_here_
  - _self_
name: key_corridor_v1
env: minigrid
env_steps: 1200000
max_decisions: 96     # random exploration needs more decisions here (0 successes in 400 random
                      # episodes at 48, 5% at 96)
