# Crafter GetStone: a wood pickaxe first, then collect stone.
name: get_stone
env: crafter
env_steps: 200000
