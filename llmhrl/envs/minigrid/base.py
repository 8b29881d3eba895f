"""Shared machinery of the fully observable MiniGrid tasks.

The paper (Appendix "MiniGrid") uses the fully observable version of each task: the
observation is the encoded 13x13 grid (object type, color, state per cell). Here the agent is
written into its cell as ``(agent, carried-object color or 0, direction)`` and what it carries is
reported separately, since MiniGrid's grid encoding does not show it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from minigrid.core.constants import COLOR_NAMES, COLOR_TO_IDX, OBJECT_TO_IDX
from minigrid.core.mission import MissionSpace
from minigrid.core.world_object import Door, Key
from minigrid.minigrid_env import MiniGridEnv

from llmhrl.envs.text import tokenize

GRID_SIZE = 13
OBJECT_TYPES = ("ball", "box", "key")

# Words that can occur in a MiniGrid goal. The high-level policy reads the goal as these
# token ids so that it can act without the LLM at deployment (issue: v1 needs the avoid list).
GOAL_VOCAB: tuple[str, ...] = (
    "<pad>", "<unk>", *COLOR_NAMES, *OBJECT_TYPES, "door", "doors",
    "open", "the", "locked", "and", "go", "to", "pick", "up", "a", "then", "avoid",
    "goto", "unlock", "drop",  # skill verbs, so skill descriptions share the goal's words
)
GOAL_TOKENS = 24
IMAGE_HIGH = np.array([max(OBJECT_TO_IDX.values()), max(COLOR_TO_IDX.values()), 3], dtype=np.uint8)


def tokenize_goal(text: str, length: int = GOAL_TOKENS) -> np.ndarray:
    """Goal text -> fixed-length int array over :data:`GOAL_VOCAB` (0 pads, 1 is unknown)."""
    return tokenize(text, GOAL_VOCAB, length)


class CheckedKey(Key):
    """A key that may be defective: it looks like any key, but does not open its door."""

    def __init__(self, color: str, defective: bool = False):
        super().__init__(color)
        self.defective = defective


class CheckedDoor(Door):
    """A door whose lock refuses defective keys (KeyCorridor v1)."""

    def toggle(self, env, pos):
        if self.is_locked and getattr(env.carrying, "defective", False):
            return False
        return super().toggle(env, pos)


class TaskEnv(MiniGridEnv):
    """Base of the MiniGrid tasks: full observation, a text goal, sparse success reward.

    The episode succeeds when the agent faces the goal object ("go to the blue box"): it then
    receives reward 1 and the episode terminates. All randomness comes from ``reset(seed=...)``.
    """

    max_episode_steps = 400

    def __init__(self, max_steps: int | None = None, **kwargs: Any):
        super().__init__(
            mission_space=MissionSpace(mission_func=lambda: "goal"),
            width=GRID_SIZE,
            height=GRID_SIZE,
            max_steps=max_steps or self.max_episode_steps,
            see_through_walls=True,
            **kwargs,
        )
        self.observation_space = spaces.Dict(
            {
                # per channel: object type, color, state (door state or agent direction)
                "image": spaces.Box(0, np.broadcast_to(IMAGE_HIGH, (GRID_SIZE, GRID_SIZE, 3)),
                                    (GRID_SIZE, GRID_SIZE, 3), dtype=np.uint8),
                "carrying": spaces.MultiDiscrete([len(OBJECT_TO_IDX), len(COLOR_TO_IDX)]),
                "goal_tokens": spaces.MultiDiscrete([len(GOAL_VOCAB)] * GOAL_TOKENS),
            }
        )
        self.goal_obj = None
        self.goal_text = ""
        self.success = False

    vocab = GOAL_VOCAB

    @staticmethod
    def tokenize(text: str, length: int = GOAL_TOKENS) -> np.ndarray:
        """Text -> token ids over :data:`GOAL_VOCAB` (goal text and skill descriptions alike)."""
        return tokenize_goal(text, length)

    # -- what subclasses provide -------------------------------------------------------
    @classmethod
    def goal_texts(cls) -> list[str]:  # pragma: no cover - abstract
        """Every goal text the task can produce (``llmhrl prior warm`` asks about each)."""
        raise NotImplementedError

    def subtasks_done(self) -> int:  # pragma: no cover - abstract
        """How many sub-tasks of the task's plan are completed in the current state (the shaped
        baseline rewards each the first time it is reached)."""
        raise NotImplementedError

    def oracle_subtask(self) -> str:  # pragma: no cover - abstract
        """The skill description a perfect planner would run next."""
        raise NotImplementedError

    # -- helpers for subclasses --------------------------------------------------------
    def _place_clear(self, obj, top, size):
        """Place ``obj`` in a room without blocking a doorway."""

        def blocks_door(env, pos):
            x, y = pos
            for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                cell = env.grid.get(x + dx, y + dy)
                if isinstance(cell, Door):
                    return True
            return False

        return self.place_obj(obj, top, size, reject_fn=blocks_door)

    def _carrying_is(self, obj_type: str, color: str) -> bool:
        c = self.carrying
        return c is not None and c.type == obj_type and c.color == color

    # -- gymnasium API -----------------------------------------------------------------
    def reset(self, *, seed=None, options=None):
        self.success = False
        self.grid_version += 1
        obs, info = super().reset(seed=seed, options=options)
        self.mission = self.goal_text
        info["goal"] = self.goal_text
        return self.gen_obs(), info

    # Incremented whenever a cell may change (reset, pick up, drop, toggle): planners key their
    # caches on it instead of re-reading the grid.
    grid_version = 0

    def step(self, action):
        if action in (self.actions.pickup, self.actions.drop, self.actions.toggle):
            self.grid_version += 1
        obs, reward, terminated, truncated, info = super().step(action)
        if not self.success:
            fx, fy = self.front_pos
            if self.goal_obj is not None and self.grid.get(fx, fy) is self.goal_obj:
                self.success = True
                reward, terminated = 1.0, True
        info["success"] = self.success
        return obs, float(reward), terminated, truncated, info

    def _encode_grid(self) -> np.ndarray:
        """``Grid.encode()`` at a fraction of its cost. Walls never move within an episode, so
        their encoding is kept from the reset; the other cells are re-encoded only when
        ``grid_version`` says a cell may have changed (agent moves and turns change none)."""
        if getattr(self, "_walls_grid", None) is not self.grid:
            img = self.grid.encode()
            w = self.width
            self._open_cells = []
            for i, c in enumerate(self.grid.grid):
                if c is None or c.type != "wall":
                    img[i % w, i // w] = (OBJECT_TO_IDX["empty"], 0, 0)
                    self._open_cells.append((i, i % w, i // w))
            self._walls_img, self._walls_grid, self._img_version = img, self.grid, None
        if self._img_version != self.grid_version:
            img = self._walls_img.copy()
            cells = self.grid.grid
            for i, x, y in self._open_cells:
                c = cells[i]
                if c is not None:
                    img[x, y] = c.encode()
            self._img, self._img_version = img, self.grid_version
        return self._img.copy()

    # A caller that steps several times and reads only the last observation (the option env
    # running a skill) sets ``defer_obs`` and calls ``observe()`` at the end; steps then return
    # ``None`` for the observation instead of encoding a grid that nobody reads.
    defer_obs = False

    def observe(self) -> dict[str, np.ndarray]:
        """The current observation, whether or not ``defer_obs`` is set."""
        defer, self.defer_obs = self.defer_obs, False
        try:
            return self.gen_obs()
        finally:
            self.defer_obs = defer

    def gen_obs(self):
        if self.defer_obs:
            return None
        image = self._encode_grid()
        carried = self.carrying
        x, y = self.agent_pos
        image[x, y] = (
            OBJECT_TO_IDX["agent"],
            COLOR_TO_IDX[carried.color] if carried is not None else 0,
            self.agent_dir,
        )
        carrying = (
            np.array([OBJECT_TO_IDX[carried.type], COLOR_TO_IDX[carried.color]])
            if carried is not None
            else np.zeros(2, dtype=np.int64)
        )
        if getattr(self, "_tokens_for", None) != self.goal_text:  # once per episode
            self._tokens, self._tokens_for = tokenize_goal(self.goal_text), self.goal_text
        return {"image": image, "carrying": carrying, "goal_tokens": self._tokens.copy()}
