"""The paper's Crafter tasks as gymnasium environments over :class:`~llmhrl.envs.crafter.game.Game`.

``make_wood_pickaxe``, ``get_stone`` and ``make_stone_pickaxe``: the episode succeeds (reward 1,
terminated) when the task's achievement is unlocked; it also ends at death or at ``length``
primitive steps. Crafter's own per-achievement and health rewards are not given: reward only on
success, for llmxhrl and vanilla alike (the shaped baseline adds its sub-task rewards on top).

The observation is what the high-level policy needs, as integer arrays: the 9x9 local
semantic map around the player (material; object or the player's facing), the inventory
counts and the goal's tokens. The captioner (:mod:`llmhrl.envs.crafter.caption`) turns the
same state into text for the prior.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from crafter import constants, objects
from gymnasium import spaces

from llmhrl.envs.crafter.caption import caption
from llmhrl.envs.crafter.game import Game
from llmhrl.envs.text import FixedGoal

MATERIALS = (None, *constants.materials)  # crafter's material ids (0 = outside the world)
MAT_ID = {m: i for i, m in enumerate(MATERIALS)}
# object channel: 0 nothing, 1-4 the player facing left/right/up/down, then creatures
FACING_ID = {(-1, 0): 1, (1, 0): 2, (0, -1): 3, (0, 1): 4}
OBJECT_ID = {objects.Cow: 5, objects.Zombie: 6, objects.Skeleton: 7, objects.Arrow: 8, objects.Plant: 9}
ITEMS = tuple(constants.items)  # health, food, drink, energy, sapling, wood, ...
VIEW = 9

GOAL_VOCAB: tuple[str, ...] = (
    "<pad>", "<unk>", "make", "a", "wood", "stone", "pickaxe", "get", "collect", "place",
    "table", "furnace", "plant", "drink", "water", "eat", "cow", "sapling", "sword", "coal",
    "iron", "sleep",
)
GOAL_TOKENS = 8



class CrafterTaskEnv(FixedGoal, gym.Env):
    """Base of the Crafter tasks; subclasses name the goal, the target and the plan."""

    goal: str = ""
    target: str = ""  # the achievement that is success
    plan: tuple[str, ...] = ()  # the achievements of the task's plan, in order (shaping)
    vocab = GOAL_VOCAB
    goal_length = GOAL_TOKENS
    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, area: int = 64, length: int = 1000, life_rate: float = 0.5,
                 zombie_rate: float = 0.3, skeleton_rate: float = 1.0, fast_worldgen: bool = True,
                 render_mode: str | None = None):
        self.game = Game(area=area, length=length, life_rate=life_rate, zombie_rate=zombie_rate,
                         skeleton_rate=skeleton_rate, fast_worldgen=fast_worldgen)
        self.render_mode = render_mode
        n_mat, n_obj = len(MATERIALS) - 1, max(OBJECT_ID.values())
        high = np.broadcast_to(np.array([n_mat, n_obj], dtype=np.uint8), (VIEW, VIEW, 2))
        self.observation_space = spaces.Dict({
            "map": spaces.Box(0, high, (VIEW, VIEW, 2), dtype=np.uint8),
            "inventory": spaces.Box(0, 9, (len(ITEMS),), dtype=np.uint8),
            "goal_tokens": spaces.MultiDiscrete([len(GOAL_VOCAB)] * GOAL_TOKENS),
        })
        self.action_space = spaces.Discrete(len(constants.actions))
        self.goal_text = self.goal
        self.success = False
        self.defer_obs = False  # the option env skips observations inside a skill
        self._goal_tokens = self.tokenize(self.goal)

    # -- the state, for skills, captioner and oracle ------------------------------------
    @property
    def world(self):
        return self.game.world

    @property
    def player(self):
        return self.game.player

    @property
    def inventory(self) -> dict[str, int]:
        return self.game.player.inventory

    @property
    def achievements(self) -> dict[str, int]:
        return self.game.player.achievements

    def count(self, material: str) -> int:
        return int(self.world.count(material)) if material in MAT_ID else 0


    def caption(self) -> str:
        """The state as text for the prior: what is near, what the agent has, its status."""
        return caption(self.world, self.player)

    def subtasks_done(self) -> int:
        """Plan achievements unlocked so far in the episode (the shaped baseline's reward)."""
        return sum(self.achievements[a] > 0 for a in self.plan)

    def oracle_subtask(self) -> str:  # pragma: no cover - abstract
        raise NotImplementedError

    # -- observation -------------------------------------------------------------------
    def observe(self) -> dict[str, np.ndarray]:
        return {"map": self.local_map(VIEW), "inventory": self.inventory_counts(), "goal_tokens": self._goal_tokens}

    def inventory_counts(self) -> np.ndarray:
        return np.fromiter((min(9, max(0, self.inventory[k])) for k in ITEMS), np.uint8, len(ITEMS))

    def local_map(self, size: int) -> np.ndarray:
        """The ``size`` x ``size`` semantic map around the player: material id; creature id
        or the player's facing (0 outside the world)."""
        world, player = self.world, self.player
        r = size // 2
        x, y = int(player.pos[0]), int(player.pos[1])
        w, h = world.area
        view = np.zeros((size, size, 2), dtype=np.uint8)
        x0, x1, y0, y1 = max(0, x - r), min(w, x + r + 1), max(0, y - r), min(h, y + r + 1)
        ox, oy = x0 - (x - r), y0 - (y - r)
        # crafter's material ids are those of MATERIALS (None first, then constants.materials)
        view[ox:ox + x1 - x0, oy:oy + y1 - y0, 0] = world._mat_map[x0:x1, y0:y1]
        ids = world._obj_map[x0:x1, y0:y1]
        for i, j in zip(*np.nonzero(ids)):
            obj = world._objects[ids[i, j]]
            code = FACING_ID[tuple(obj.facing)] if obj is player else OBJECT_ID.get(type(obj), 0)
            view[ox + i, oy + j, 1] = code
        return view

    # -- gymnasium API -----------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options=None):
        super().reset(seed=seed)
        if seed is None:  # the next world of this env's stream
            seed = int(self.np_random.integers(2**31 - 1))
        self.game.reset(seed=seed)
        self.success = False
        return self.observe(), {"goal": self.goal_text}

    def step(self, action: int):
        over = self.game.step(int(action))
        self.success = self.achievements[self.target] > 0
        dead = self.player.health <= 0
        terminated = self.success or dead
        truncated = bool(over and not terminated)
        obs = None if self.defer_obs else self.observe()
        return obs, float(self.success), terminated, truncated, {"success": self.success}

    def render(self) -> np.ndarray:
        return self.game.image()

    # -- Crafter's benchmark metric ------------------------------------------------------
    def episode_summary(self) -> list[str]:
        """The achievements unlocked in the episode so far."""
        return sorted(a for a, n in self.achievements.items() if n > 0)

    @staticmethod
    def summarize(summaries: list[list[str]]) -> dict:
        """Crafter's achievement score over episodes (Hafner 2021): the geometric mean
        ``exp(mean_i ln(1 + s_i)) - 1`` of the success rates s_i (in %) of all 22 achievements."""
        return {"crafter_score": achievement_score(summaries),
                "achievement_rates": {a: 100.0 * float(np.mean([a in s for s in summaries]))
                                      for a in constants.achievements}}

    # -- helpers for the oracle ----------------------------------------------------------
    def _wood_plan(self, pickaxes: tuple[str, ...]) -> str | None:
        """The next step towards a table and ``pickaxes`` (in order), or None when all are made."""
        inv = self.inventory
        table = self.count("table") > 0
        need = [p for p in pickaxes if inv[p] < 1]
        if not need:
            return None
        uses = constants.make
        wood = (0 if table else constants.place["table"]["uses"]["wood"]) + sum(
            uses[p]["uses"].get("wood", 0) for p in need)
        if need[0] == "stone_pickaxe" and inv["stone"] < uses["stone_pickaxe"]["uses"]["stone"]:
            return "collect stone" if inv["wood"] >= wood else "collect wood"
        if inv["wood"] < wood:
            return "collect wood"
        if not table:
            return "place table"
        return "make " + need[0].replace("_", " ")


class MakeWoodPickaxeEnv(CrafterTaskEnv):
    goal = "make a wood pickaxe"
    target = "make_wood_pickaxe"
    plan = ("collect_wood", "place_table", "make_wood_pickaxe")

    def oracle_subtask(self) -> str:
        return self._wood_plan(("wood_pickaxe",)) or "make wood pickaxe"


class GetStoneEnv(CrafterTaskEnv):
    goal = "collect stone"
    target = "collect_stone"
    plan = ("collect_wood", "place_table", "make_wood_pickaxe", "collect_stone")

    def oracle_subtask(self) -> str:
        return self._wood_plan(("wood_pickaxe",)) or "collect stone"


class MakeStonePickaxeEnv(CrafterTaskEnv):
    goal = "make a stone pickaxe"
    target = "make_stone_pickaxe"
    plan = ("collect_wood", "place_table", "make_wood_pickaxe", "collect_stone", "make_stone_pickaxe")

    def oracle_subtask(self) -> str:
        return self._wood_plan(("wood_pickaxe", "stone_pickaxe")) or "make stone pickaxe"


def achievement_score(summaries: list[list[str]]) -> float:
    """Crafter's score, in %: geometric mean of (1 + success rate in %) over achievements, - 1."""
    rates = np.array([100.0 * np.mean([a in s for s in summaries]) for a in constants.achievements])
    return float(np.exp(np.mean(np.log(1.0 + rates))) - 1.0)

