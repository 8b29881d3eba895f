# Crafter MakeStonePickaxe: wood, table, wood pickaxe, stone, stone pickaxe.
defaults:
  - /schema/task/make_stone_pickaxe@_here_
  - _self_
name: make_stone_pickaxe
env: crafter
env_steps: 300000
