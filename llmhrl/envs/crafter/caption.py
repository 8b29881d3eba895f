"""Crafter state -> text for the prior, in the manner of ELLM (Du et al., 2023), which the
paper's Crafter prompts follow: what is near the agent, what it holds, and its status.

    Near you: cow, table, tree, water. You have: 3 wood, 1 wood pickaxe. You feel: thirsty.

Only what can matter to a plan is named: ground (grass, sand, path) is left out, items are
listed in a fixed order, and a status is named only when it is low (3 or less of 9), so the
same situation always reads the same (and an LLM cache keeps hitting).
"""

from __future__ import annotations

import numpy as np
from crafter import constants

GROUND = {"grass", "sand", "path"}
STATUS = {"health": "hurt", "food": "hungry", "drink": "thirsty", "energy": "tired"}
CREATURES = {"Cow": "cow", "Zombie": "zombie", "Skeleton": "skeleton", "Arrow": "arrow",
             "Plant": "sapling"}
RADIUS = 4  # the 9x9 area around the agent


def near(world, player, radius: int = RADIUS) -> list[str]:
    """Names of the materials and creatures within ``radius`` cells, sorted."""
    x, y = int(player.pos[0]), int(player.pos[1])
    w, h = world.area
    box = (slice(max(0, x - radius), min(w, x + radius + 1)), slice(max(0, y - radius), min(h, y + radius + 1)))
    names = {world._mat_names[int(i)] for i in np.unique(world._mat_map[box])} - GROUND - {None}
    for i in np.unique(world._obj_map[box]):
        obj = world._objects[int(i)] if i else None
        if obj is not None and obj is not player:
            names.add(CREATURES.get(type(obj).__name__, type(obj).__name__.lower()))
    return sorted(names)


def _item(name: str, n: int) -> str:
    return f"{n} {name.replace('_', ' ')}"


def caption(world, player) -> str:
    seen = near(world, player)
    inv = player.inventory
    held = [_item(k, int(v)) for k, v in inv.items()
            if k not in STATUS and v > 0 and k in constants.items]
    low = [word for k, word in STATUS.items() if inv[k] <= 3]
    parts = [f"Near you: {', '.join(seen) if seen else 'nothing but ground'}.",
             f"You have: {', '.join(held)}." if held else "You have nothing."]
    if low:
        parts.append(f"You feel: {', '.join(low)}.")
    return " ".join(parts)
