# UnlockReach: key -> unlock door -> go to the goal object.
name: unlock_reach
env: minigrid
env_steps: 150000     # default training budget in primitive steps
