"""UnlockReach (paper Sec. 4.1).

A 13x13 grid split by a wall into two rooms joined by a locked door. The goal object lies in the
room behind the door; the key of the door's color lies on the agent's side, with a distractor
object on each side.

- Sees: the full grid, what it carries, the goal text
  ("open the locked green door and go to the blue box").
- Does: MiniGrid's primitive actions (through skills at the high level).
- Rewarded: 1 when it faces the goal object, 0 otherwise; the episode then ends.

Oracle plan: pick:<door>:key -> unlock:<door>:door -> goto:<color>:<type>.
"""

from __future__ import annotations

from minigrid.core.constants import COLOR_NAMES
from minigrid.core.grid import Grid
from minigrid.core.world_object import Ball, Box

from llmhrl.envs.minigrid.base import OBJECT_TYPES, CheckedDoor, CheckedKey, TaskEnv

_MAKE = {"ball": Ball, "box": Box, "key": CheckedKey}


class UnlockReachEnv(TaskEnv):
    """Find the key of the locked door's color, unlock the door, go to the goal object."""

    max_episode_steps = 300

    def _gen_grid(self, width, height):
        self.grid = Grid(width, height)
        self.grid.wall_rect(0, 0, width, height)
        split = self._rand_int(4, width - 4)
        self.grid.vert_wall(split, 0)
        door_color, goal_color, d1, d2 = (self._rand_elem(COLOR_NAMES) for _ in range(4))
        self.door = CheckedDoor(door_color, is_locked=True)
        self.grid.set(split, self._rand_int(1, height - 1), self.door)

        left = ((1, 1), (split - 1, height - 2))
        right = ((split + 1, 1), (width - split - 2, height - 2))
        near, far = (left, right) if self._rand_bool() else (right, left)

        goal_type = self._rand_elem(("ball", "box"))
        self.goal_obj = _MAKE[goal_type](goal_color)
        self._place_clear(self.goal_obj, *far)
        # Distractors never share type and color with the goal object or the key.
        taken = {(goal_type, goal_color), ("key", door_color)}
        for color, room in ((d1, far), (d2, near)):
            kind = self._rand_elem(OBJECT_TYPES)
            if (kind, color) in taken:
                kind, color = "ball" if kind != "ball" else "box", color
            if (kind, color) in taken:
                continue
            taken.add((kind, color))
            self._place_clear(_MAKE[kind](color), *room)
        self._place_clear(CheckedKey(door_color), *near)
        self.place_agent(*near)
        self.goal_text = f"open the locked {door_color} door and go to the {goal_color} {goal_type}"
        self.mission = self.goal_text

    @classmethod
    def goal_texts(cls) -> list[str]:
        """Every goal text an episode can have (layouts aside), in a fixed order."""
        return [f"open the locked {door} door and go to the {color} {kind}"
                for door in COLOR_NAMES for color in COLOR_NAMES for kind in ("ball", "box")]

    def subtasks_done(self) -> int:
        """Sub-tasks of the plan completed now, for the shaped baseline: key held, door unlocked."""
        unlocked = not self.door.is_locked
        return int(unlocked or self._carrying_is("key", self.door.color)) + int(unlocked)

    def oracle_subtask(self) -> str:
        color = self.door.color
        if self.door.is_locked:
            if self._carrying_is("key", color):
                return f"unlock:{color}:door"
            if self.carrying is not None:
                return "drop"
            return f"pick:{color}:key"
        return f"goto:{self.goal_obj.color}:{self.goal_obj.type}"
