# Crafter MakeStonePickaxe: wood, table, wood pickaxe, stone, stone pickaxe.
name: make_stone_pickaxe
env: crafter
env_steps: 300000
