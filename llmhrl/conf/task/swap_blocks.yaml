# uArm SwapBlocks: swap the blocks' zones through the empty zone (paper: 100 and 300 episodes).
name: swap_blocks
env: uarm
episodes: 100
