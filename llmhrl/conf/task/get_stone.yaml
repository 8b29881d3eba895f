# Crafter GetStone: a wood pickaxe first, then collect stone.
defaults:
  - /schema/task/get_stone@_here_
  - _self_
name: get_stone
env: crafter
env_steps: 200000
