# uArm SwapBlocks: swap the blocks' zones through the empty zone (paper: 100 and 300 episodes).
defaults:
  - /schema/task/swap_blocks@_here_
  - _self_
name: swap_blocks
env: uarm
episodes: 100
