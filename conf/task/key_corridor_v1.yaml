# KeyCorridor v1: closed rooms, defective keys named only by the goal's "avoid ..." list.
name: key_corridor_v1
env: minigrid
env_steps: 500000
