"""KeyCorridor v0 and v1 (paper Sec. 4.1, Appendix Fig. "MiniGrid").

A 13x13 grid of 3x3 rooms (5x5 with walls). The middle column is one corridor; the six side
rooms open onto it through doors of six different colors. One side room is locked; the goal
object lies inside it and the key of its door's color lies in another side room.

- v0: the unlocked side doors stand open.
  Goal: "pick up a purple key, then open the purple door and go to the red ball".
  Oracle plan: pick:<c>:key -> unlock:<c>:door -> goto:<goal>.
- v1: the unlocked side doors are closed and three rooms hold a key of the locked door's
  color; two of those keys are defective (they look the same but do not open the door). The goal
  text names the doors of the rooms to avoid: "..., avoid the yellow and grey doors".
  Oracle plan: open:<good room>:door -> pick:<c>:key -> unlock:<c>:door -> goto:<goal>.

Sees the full grid, what it carries and the goal text; rewarded 1 on facing the goal object.
"""

from __future__ import annotations

import re

from minigrid.core.constants import COLOR_NAMES
from minigrid.core.grid import Grid
from minigrid.core.world_object import Ball, Box

from llmhrl.envs.minigrid.base import OBJECT_TYPES, CheckedDoor, CheckedKey, TaskEnv

_MAKE = {"ball": Ball, "box": Box, "key": CheckedKey}
ROOM = 4  # room pitch: 3 interior cells plus one wall


class KeyCorridorV0Env(TaskEnv):
    """Find the key in a side room, unlock the locked room, go to the goal object."""

    max_episode_steps = 400
    doors_open = True
    n_defective = 0

    def _room(self, col: int, row: int):
        return (col * ROOM + 1, row * ROOM + 1), (ROOM - 1, ROOM - 1)

    def _gen_grid(self, width, height):
        self.grid = Grid(width, height)
        for i in range(0, width, ROOM):
            self.grid.vert_wall(i, 0)
        for j in range(0, height, ROOM):
            self.grid.horz_wall(0, j)
        # Corridor: the middle column with the walls between its rooms removed.
        for j in (ROOM, 2 * ROOM):
            for x in range(ROOM + 1, 2 * ROOM):
                self.grid.set(x, j, None)

        sides = [(c, r) for c in (0, 2) for r in range(3)]
        colors = list(COLOR_NAMES)
        self.np_random.shuffle(colors)
        self.doors = {}
        for (col, row), color in zip(sides, colors):
            wall_x = ROOM if col == 0 else 2 * ROOM
            door = CheckedDoor(color, is_open=self.doors_open)
            self.grid.set(wall_x, row * ROOM + self._rand_int(1, ROOM), door)
            self.doors[(col, row)] = door

        order = [sides[i] for i in self.np_random.permutation(len(sides))]
        locked_room, key_room = order[0], order[1]
        defective_rooms, others = order[2 : 2 + self.n_defective], order[2 + self.n_defective :]
        self.door = self.doors[locked_room]
        self.door.is_locked, self.door.is_open = True, False
        self.good_room_door = self.doors[key_room]
        key_color = self.door.color

        goal_type = self._rand_elem(("ball", "box"))
        goal_color = self._rand_elem(COLOR_NAMES)
        self.goal_obj = _MAKE[goal_type](goal_color)
        self._place_clear(self.goal_obj, *self._room(*locked_room))
        self._place_clear(CheckedKey(key_color), *self._room(*key_room))
        for room in defective_rooms:
            self._place_clear(CheckedKey(key_color, defective=True), *self._room(*room))
        taken = {(goal_type, goal_color), ("key", key_color)}
        for room in others:
            kind, color = self._rand_elem(OBJECT_TYPES), self._rand_elem(COLOR_NAMES)
            if (kind, color) not in taken:
                taken.add((kind, color))
                self._place_clear(_MAKE[kind](color), *self._room(*room))

        self.place_agent(*self._room(1, self._rand_int(0, 3)))
        self.goal_text = (
            f"pick up a {key_color} key, then open the {key_color} door "
            f"and go to the {goal_color} {goal_type}"
        )
        if defective_rooms:
            avoid = [self.doors[r].color for r in defective_rooms]
            self.goal_text += ", avoid the " + " and ".join(avoid) + " doors"
        self.mission = self.goal_text

    @classmethod
    def goal_texts(cls) -> list[str]:
        """Every goal text an episode can have (layouts aside), in a fixed order."""
        out = []
        for key in COLOR_NAMES:
            for color in COLOR_NAMES:
                for kind in ("ball", "box"):
                    base = f"pick up a {key} key, then open the {key} door and go to the {color} {kind}"
                    if not cls.n_defective:
                        out.append(base)
                        continue
                    others = [c for c in COLOR_NAMES if c != key]
                    out += [f"{base}, avoid the {a} and {b} doors" for a in others for b in others if a != b]
        return out

    def oracle_subtask(self) -> str:
        color = self.door.color
        if not self.door.is_locked:
            return f"goto:{self.goal_obj.color}:{self.goal_obj.type}"
        if self.carrying is not None:
            if self._carrying_is("key", color) and not getattr(self.carrying, "defective", False):
                return f"unlock:{color}:door"
            return "drop"
        door = self._key_room_door()
        if not door.is_open:
            return f"open:{door.color}:door"
        return f"pick:{color}:key"

    def subtasks_done(self) -> int:
        """Sub-tasks of the plan completed now, for the shaped baseline: (v1: the key room's door
        opened,) the working key held, the locked door unlocked."""
        key_held = self._carrying_is("key", self.door.color) and not getattr(self.carrying, "defective", False)
        stages = [key_held or not self.door.is_locked, not self.door.is_locked]
        if self.n_defective:
            stages.insert(0, self.good_room_door.is_open or stages[0])
        return sum(stages)

    def avoided_colors(self) -> list[str]:
        """The door colors the goal text says to avoid ("..., avoid the yellow and grey doors")."""
        m = re.search(r"avoid the (.+) doors?$", self.goal_text)
        return re.split(r", | and ", m.group(1)) if m else []

    def _key_room_door(self):
        """The door of a room that holds a key of the locked door's color and is not named in the
        goal's avoid list: what an oracle reads from the goal text and the (fully observed) grid."""
        avoid = set(self.avoided_colors())
        for (col, row), door in self.doors.items():
            if door is self.door or door.color in avoid:
                continue
            (x0, y0), (w, h) = self._room(col, row)
            if any(isinstance(c, CheckedKey) and c.color == self.door.color
                   for x in range(x0, x0 + w) for y in range(y0, y0 + h) for c in [self.grid.get(x, y)]):
                return door
        return self.good_room_door  # the key was carried out of its room: any open door does


class KeyCorridorV1Env(KeyCorridorV0Env):
    """KeyCorridor with closed side doors and defective keys named only in the goal text."""

    doors_open = False
    n_defective = 2
