# Crafter MakeWoodPickaxe: collect wood -> place table -> make wood pickaxe.
defaults:
  - /schema/task/make_wood_pickaxe@_here_
  - _self_
name: make_wood_pickaxe
env: crafter
env_steps: 150000
