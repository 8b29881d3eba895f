"""Crafter skills executed by a planner over the semantic map.

Each skill is described in plain words ("collect wood", "place table", "make wood pickaxe") and
ends when its achievement counter goes up (success), when a precondition is missing or no
target can be reached (failure, at once: a skill never hangs on the impossible), or when its
budget of primitive steps runs out.

- *collect* / *drink* / *eat* skills walk a shortest path (breadth-first search over walkable,
  free cells, never lava) to a cell next to the nearest target, face it and ``do`` until the
  achievement counts; a path blocked by a creature is re-planned, a moving cow is re-targeted;
- *place* skills need the material in the inventory and put it on the faced cell, stepping to
  a spot where the cell ahead takes it;
- *make* skills need the materials and a table (and furnace) within the 3x3 area around the
  agent, walking to the nearest table first.

The task skills and the distractors an LLM should reject ("drink water", "eat cow", "collect
sapling", "place plant", "make wood sword", ...) share this code.
"""

from __future__ import annotations

from collections import deque

import numpy as np
from crafter import constants, objects

from llmhrl.skills.base import Skill, SkillLibrary, SkillStatus

ACTIONS = {name: i for i, name in enumerate(constants.actions)}
NOOP, DO = ACTIONS["noop"], ACTIONS["do"]
MOVES = {(-1, 0): ACTIONS["move_left"], (1, 0): ACTIONS["move_right"],
         (0, -1): ACTIONS["move_up"], (0, 1): ACTIONS["move_down"]}
DIRS = tuple(MOVES)
SAFE = frozenset(("grass", "sand", "path"))  # walkable for a plan (the player could enter lava)
ENTERABLE = frozenset(constants.walkable) | {"lava"}  # where a move takes the player


def _grid(world, names) -> np.ndarray:
    """Boolean map of the cells whose material is one of ``names``."""
    lut = np.zeros(256, dtype=bool)
    lut[[world._mat_ids[n] for n in names if n in world._mat_ids]] = True
    return lut[world._mat_map]


def bfs(world, start, goal: np.ndarray) -> list[tuple[int, int]] | None:
    """Shortest path over safe, free cells from ``start`` to any cell where ``goal`` is True
    (``goal`` need not be walkable only at the end: the search stops on reaching it).
    Returns the cells after ``start`` (empty when ``start`` is a goal), or None."""
    sx, sy = int(start[0]), int(start[1])
    if goal[sx, sy]:
        return []
    free = _grid(world, SAFE) & (world._obj_map == 0)
    w, h = world.area
    parent = {(sx, sy): None}
    queue = deque([(sx, sy)])
    while queue:
        cx, cy = queue.popleft()
        for dx, dy in DIRS:
            nx, ny = cx + dx, cy + dy
            if not (0 <= nx < w and 0 <= ny < h) or (nx, ny) in parent or not free[nx, ny]:
                continue
            parent[(nx, ny)] = (cx, cy)
            if goal[nx, ny]:
                path, node = [], (nx, ny)
                while node != (sx, sy):
                    path.append(node)
                    node = parent[node]
                return path[::-1]
            queue.append((nx, ny))
    return None


def _adjacent(mask: np.ndarray) -> np.ndarray:
    """Cells 4-adjacent to a True cell of ``mask``."""
    out = np.zeros_like(mask)
    out[1:, :] |= mask[:-1, :]
    out[:-1, :] |= mask[1:, :]
    out[:, 1:] |= mask[:, :-1]
    out[:, :-1] |= mask[:, 1:]
    return out


def _around(mask: np.ndarray) -> np.ndarray:
    """Cells within Chebyshev distance 1 of a True cell (crafter's ``nearby(pos, 1)``)."""
    out = mask.copy()
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            shifted = np.zeros_like(mask)
            xs = slice(max(dx, 0), mask.shape[0] + min(dx, 0))
            xd = slice(max(-dx, 0), mask.shape[0] + min(-dx, 0))
            ys = slice(max(dy, 0), mask.shape[1] + min(dy, 0))
            yd = slice(max(-dy, 0), mask.shape[1] + min(-dy, 0))
            shifted[xs, ys] = mask[xd, yd]
            out |= shifted
    return out


class CrafterSkill(Skill):
    """A skill that succeeds when ``achievement`` goes up."""

    achievement = ""

    def __init__(self, description: str, budget: int = 120):
        super().__init__(description, budget)
        self._start = 0
        self._path: list[tuple[int, int]] | None = None

    def begin(self, env) -> None:
        self._start = env.achievements[self.achievement]
        self._path = None

    def done(self, env) -> bool:
        return env.achievements[self.achievement] > self._start

    def missing(self, env) -> bool:
        """A precondition the agent cannot satisfy by acting now (e.g. no pickaxe)."""
        return False

    def reachable(self, env) -> bool:
        """Whether a safe path leads to where the skill acts (the learned skills' applicability
        test; the planner finds out while walking)."""
        return True

    def act(self, env):
        if self.done(env):
            return SkillStatus.SUCCESS
        if self.missing(env):
            return SkillStatus.FAILURE
        return self.step(env)

    def step(self, env):  # pragma: no cover - abstract
        raise NotImplementedError

    # -- navigation ----------------------------------------------------------------------
    def walk(self, env, goal: np.ndarray):
        """Next move towards a cell of ``goal``; None once there; FAILURE if unreachable."""
        pos = (int(env.player.pos[0]), int(env.player.pos[1]))
        if goal[pos]:
            self._path = None
            return None
        path = self._path
        if path and pos in path:  # moved along the plan: drop what is behind
            path = path[path.index(pos) + 1:]
        if not path or not goal[path[-1]] or not self._free(env, path[0], pos):
            path = bfs(env.world, pos, goal)
            if path is None:
                return SkillStatus.FAILURE
            if not path:
                return None
        self._path = path
        nxt = path[0]
        return MOVES[(nxt[0] - pos[0], nxt[1] - pos[1])]

    @staticmethod
    def _free(env, cell, pos) -> bool:
        if abs(cell[0] - pos[0]) + abs(cell[1] - pos[1]) != 1:
            return False
        material, obj = env.world[cell]
        return obj is None and material in SAFE

    @staticmethod
    def face(env, target_mask: np.ndarray):
        """The move that turns the agent towards an adjacent target cell (a blocked move only
        turns it), or DO when it already faces one."""
        px, py = int(env.player.pos[0]), int(env.player.pos[1])
        fx, fy = env.player.facing
        w, h = env.world.area
        if 0 <= px + fx < w and 0 <= py + fy < h and target_mask[px + fx, py + fy]:
            return DO
        for d in DIRS:
            x, y = px + d[0], py + d[1]
            if 0 <= x < w and 0 <= y < h and target_mask[x, y]:
                return MOVES[d]
        return None


class Collect(CrafterSkill):
    """Walk next to the nearest ``material`` (tree, stone, water, grass, ...) and ``do`` on it."""

    def __init__(self, description: str, material: str, achievement: str, budget: int = 120):
        super().__init__(description, budget)
        self.material, self.achievement = material, achievement
        self.requires = constants.collect[material]["require"]

    def missing(self, env) -> bool:
        return any(env.inventory[k] < v for k, v in self.requires.items())

    def _target(self, env) -> np.ndarray:
        target = _grid(env.world, (self.material,))
        if self.material == "grass":  # saplings hide in grass that no creature stands on
            target &= env.world._obj_map == 0
        return target

    def reachable(self, env) -> bool:
        target = self._target(env)
        return bool(target.any()) and bfs(env.world, env.player.pos, _adjacent(target)) is not None

    def step(self, env):
        target = self._target(env)
        if not target.any():
            return SkillStatus.FAILURE
        act = self.face(env, target)
        if act is not None:
            return act
        return self.walk(env, _adjacent(target)) or SkillStatus.FAILURE


class EatCow(CrafterSkill):
    """Chase the nearest cow and hit it until it is eaten (re-targeted as it wanders)."""

    achievement = "eat_cow"

    def step(self, env):
        mask = np.zeros(env.world.area, dtype=bool)
        for obj in env.world.objects:
            if isinstance(obj, objects.Cow):
                mask[tuple(obj.pos)] = True
        if not mask.any():
            return SkillStatus.FAILURE
        act = self.face(env, mask)
        if act is not None:
            return act
        self._path = None  # cows move: plan afresh every step
        return self.walk(env, _adjacent(mask)) or SkillStatus.FAILURE


class Place(CrafterSkill):
    """Put ``name`` (table, stone, plant, furnace) on the faced cell."""

    def __init__(self, description: str, name: str, budget: int = 40):
        super().__init__(description, budget)
        self.name, self.achievement = name, f"place_{name}"
        info = constants.place[name]
        self.uses, self.where = info["uses"], set(info["where"])

    def missing(self, env) -> bool:
        return any(env.inventory[k] < v for k, v in self.uses.items())

    def _takes(self, env, cell) -> bool:
        material, obj = env.world[cell]
        return obj is None and material in self.where

    def step(self, env):
        px, py = int(env.player.pos[0]), int(env.player.pos[1])
        fx, fy = env.player.facing
        if self._takes(env, (px + fx, py + fy)):
            return ACTIONS[f"place_{self.name}"]
        # A faced cell can only be chosen by walking: step where the cell ahead takes it.
        for d in DIRS:
            one, two = (px + d[0], py + d[1]), (px + 2 * d[0], py + 2 * d[1])
            if self._free(env, one, (px, py)) and self._takes(env, two):
                return MOVES[d]
        for d in DIRS:  # a move the player cannot make turns it: face water that takes it
            one = (px + d[0], py + d[1])  # (never lava: the player would walk in)
            if self._takes(env, one) and env.world[one][0] not in ENTERABLE:
                return MOVES[d]
        for d in DIRS:  # nothing nearby takes it: move on and look again
            if self._free(env, (px + d[0], py + d[1]), (px, py)):
                return MOVES[d]
        return SkillStatus.FAILURE


class Make(CrafterSkill):
    """Craft ``name`` (wood pickaxe, stone sword, ...) next to the stations it needs."""

    def __init__(self, description: str, name: str, budget: int = 120):
        super().__init__(description, budget)
        self.name, self.achievement = name, f"make_{name}"
        info = constants.make[name]
        self.uses, self.nearby = info["uses"], tuple(info["nearby"])

    def missing(self, env) -> bool:
        if any(env.inventory[k] < v for k, v in self.uses.items()):
            return True
        return any(env.count(s) == 0 for s in self.nearby)  # no table (furnace) in the world

    def _goal(self, env) -> np.ndarray:
        """Where the stations are all within reach (crafter's ``nearby(pos, 1)``)."""
        goal = np.ones(env.world.area, dtype=bool)
        for station in self.nearby:
            goal &= _around(_grid(env.world, (station,)))
        return goal

    def reachable(self, env) -> bool:
        return bfs(env.world, env.player.pos, self._goal(env)) is not None

    def step(self, env):
        move = self.walk(env, self._goal(env))
        if move is None:
            return ACTIONS[f"make_{self.name}"]
        return move


def crafter_skills(budget: int = 120) -> SkillLibrary:
    """The Crafter skill library, the same for every task: the pickaxe chain first, then the
    distractors."""
    skills: list[Skill] = [
        Collect("collect wood", "tree", "collect_wood", budget),
        Place("place table", "table"),
        Make("make wood pickaxe", "wood_pickaxe", budget),
        Collect("collect stone", "stone", "collect_stone", budget),
        Make("make stone pickaxe", "stone_pickaxe", budget),
        Collect("collect coal", "coal", "collect_coal", budget),
        Collect("drink water", "water", "collect_drink", budget),
        EatCow("eat cow", budget),
        Collect("collect sapling", "grass", "collect_sapling", budget),
        Place("place plant", "plant"),
        Place("place stone", "stone"),
        Place("place furnace", "furnace"),
        Make("make wood sword", "wood_sword", budget),
        Make("make stone sword", "stone_sword", budget),
    ]
    return SkillLibrary(skills, noop_action=NOOP)
