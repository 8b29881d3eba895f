# KeyCorridor v0: the key lies in a side room; unlock the locked room, go to the goal object.
defaults:
  - /schema/task/key_corridor_v0@_here_
  - _self_
name: key_corridor_v0
env: minigrid
env_steps: 300000
