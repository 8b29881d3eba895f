# UnlockReach: key -> unlock door -> go to the goal object.
defaults:
  - /schema/task/unlock_reach@_here_
  - _self_
name: unlock_reach
env: minigrid
env_steps: 150000     # default training budget in primitive steps
