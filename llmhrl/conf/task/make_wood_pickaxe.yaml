# Crafter MakeWoodPickaxe: collect wood -> place table -> make wood pickaxe.
name: make_wood_pickaxe
env: crafter
env_steps: 150000
