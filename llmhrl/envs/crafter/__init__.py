"""Crafter (Hafner, 2021) tasks: make_wood_pickaxe, get_stone, make_stone_pickaxe."""
