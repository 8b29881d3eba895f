"""The uArm block world of the paper's appendix, simulated.

A table has three zones (A, B, C). A red and a green block lie in two of them; in DeskCleanUp a
tray sits in one zone and takes both blocks. The state is the paper's four discrete values
``[arm_location, holding, red_location, green_location]``: the arm is over zone 0-2, holds
nothing (0), the red (1) or the green block (2), and a block is in zone 0-2 or held (3).

Primitive actions are the arm's own motions, each one G-code command sequence on the real arm
(:mod:`llmhrl.robot.uarm`): move over zone A/B/C, grip (lower, suction on, lift) and release
(lower, suction off, lift), and wait. A grip over a zone without a free block, or a release where the
block may not go (a zone other than the tray's that holds a block), leaves the state as it was.

- ``desk_cleanup``: both blocks into the tray (success when both rest in its zone);
- ``swap_blocks``: swap the blocks' zones, which needs the empty zone.

The blocks' placement is drawn from ``layout_seed`` (the run's seed, by default), the arm's start
from each episode's seed: the paper's four-value state does not say which zones are the goal,
so for a table over it to be a policy the task must be the same in every episode, as on the
real table (``layout_seed=None`` draws a new placement every episode). Reward 1 on success,
which ends the episode.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from llmhrl.envs.text import FixedGoal

ZONES = ("A", "B", "C")
HELD = 3
NOTHING, RED, GREEN = 0, 1, 2
COLORS = {RED: "red", GREEN: "green"}
MOVE_A, MOVE_B, MOVE_C, GRIP, RELEASE, WAIT = range(6)
ACTIONS = ("move_a", "move_b", "move_c", "grip", "release", "wait")

GOAL_VOCAB = ("<pad>", "<unk>", "put", "the", "red", "and", "green", "blocks", "in", "tray",
              "swap", "zone", "a", "b", "c", "pick", "place", "move", "arm", "to", "block")
GOAL_TOKENS = 8


class BlockWorldEnv(FixedGoal, gym.Env):
    """Base of the two block tasks; subclasses give the layout, success and the oracle."""

    goal = ""
    vocab = GOAL_VOCAB
    goal_length = GOAL_TOKENS
    has_tray = False

    def __init__(self, tray_zone: int = 2, max_steps: int = 60, layout_seed: int | None = 0):
        self.tray_zone, self.max_steps = int(tray_zone), int(max_steps)
        self.layout_seed = layout_seed
        self.observation_space = spaces.Dict({
            "state": spaces.MultiDiscrete([3, 3, 4, 4]),
            "goal_tokens": spaces.MultiDiscrete([len(GOAL_VOCAB)] * GOAL_TOKENS),
        })
        self.action_space = spaces.Discrete(len(ACTIONS))
        self.goal_text = self.goal
        self._goal_tokens = self.tokenize(self.goal)
        self.arm, self.holding, self.loc = 0, NOTHING, {RED: 0, GREEN: 1}
        self.success = False
        self.steps = 0

    # -- the state ---------------------------------------------------------------------
    @property
    def state(self) -> tuple[int, int, int, int]:
        return self.arm, self.holding, self.loc[RED], self.loc[GREEN]

    def set_state(self, state, start: bool = False) -> None:
        """Put the world in ``state`` (for tests and for the real arm's state estimator);
        ``start``: it is an episode's initial layout (the real table's at the first reading)."""
        self.arm, self.holding, red, green = (int(v) for v in state)
        self.loc = {RED: red, GREEN: green}
        if start:
            self._begin()
        self.success = self._solved()

    def _begin(self) -> None:
        """Episode-start bookkeeping of a task (SwapBlocks remembers the start layout)."""

    def blocks_in(self, zone: int) -> list[int]:
        return [c for c, z in self.loc.items() if z == zone]

    def caption(self) -> str:
        """The state in words, for the prior: "The red block is in zone A, ..."."""
        parts = []
        for c in (RED, GREEN):
            z = self.loc[c]
            where = "held by the arm" if z == HELD else f"in zone {ZONES[z]}" + (
                " (the tray)" if self.tray_zone == z and self.has_tray else "")
            parts.append(f"the {COLORS[c]} block is {where}")
        held = "nothing" if self.holding == NOTHING else f"the {COLORS[self.holding]} block"
        return f"The arm is over zone {ZONES[self.arm]}, holding {held}; " + ", ".join(parts) + "."

    def _solved(self) -> bool:  # pragma: no cover - abstract
        raise NotImplementedError

    def _layout(self, rng: np.random.Generator) -> tuple[int, int]:
        zones = rng.permutation(3)
        return int(zones[0]), int(zones[1])

    # -- dynamics ----------------------------------------------------------------------
    def transition(self, action: int) -> None:
        """One primitive arm motion (the simulator's whole physics)."""
        if action in (MOVE_A, MOVE_B, MOVE_C):
            self.arm = action - MOVE_A
        elif action == GRIP and self.holding == NOTHING:
            here = self.blocks_in(self.arm)
            if here:  # on a tray, the block put in last lies on top
                block = here[-1] if len(here) == 1 else self._top
                self.holding, self.loc[block] = block, HELD
        elif action == RELEASE and self.holding != NOTHING:
            here = self.blocks_in(self.arm)
            if not here or (self.has_tray and self.arm == self.tray_zone):
                self._top = self.holding
                self.loc[self.holding], self.holding = self.arm, NOTHING

    _top = RED

    # -- gymnasium API -----------------------------------------------------------------
    def observe(self) -> dict[str, np.ndarray]:
        return {"state": np.array(self.state, dtype=np.int64), "goal_tokens": self._goal_tokens}

    def reset(self, *, seed: int | None = None, options=None):
        super().reset(seed=seed)
        rng = self.np_random if self.layout_seed is None else np.random.default_rng(self.layout_seed)
        red, green = self._layout(rng)
        self.arm = int(self.np_random.integers(3))
        self.holding, self.loc, self._top = NOTHING, {RED: red, GREEN: green}, RED
        self.steps = 0
        self._begin()
        self.success = self._solved()
        return self.observe(), {"goal": self.goal_text}

    def step(self, action: int):
        self.transition(int(action))
        self.steps += 1
        self.success = self._solved()
        truncated = self.steps >= self.max_steps and not self.success
        return self.observe(), float(self.success), self.success, truncated, {"success": self.success}


class DeskCleanUpEnv(BlockWorldEnv):
    """DeskCleanUp: pick up the blocks and place them in the tray (in ``tray_zone``)."""

    goal = "put the red and green blocks in the tray"
    has_tray = True

    def _layout(self, rng):
        others = [z for z in range(3) if z != self.tray_zone]
        rng.shuffle(others)
        return others[0], others[1]

    def _solved(self) -> bool:
        return self.loc[RED] == self.tray_zone and self.loc[GREEN] == self.tray_zone

    def subtasks_done(self) -> int:
        return sum(z == self.tray_zone for z in self.loc.values())

    def oracle_subtask(self) -> str:
        if self.holding != NOTHING:
            return f"place in zone {ZONES[self.tray_zone].lower()}"
        block = next(c for c in (RED, GREEN) if self.loc[c] != self.tray_zone)
        return f"pick {COLORS[block]} block"


class SwapBlocksEnv(BlockWorldEnv):
    """SwapBlocks: the red block goes to the green block's zone and back; the third zone is the
    only free place to put one of them down in between."""

    goal = "swap the red and green blocks"

    def _begin(self) -> None:
        self.start = dict(self.loc)

    def _solved(self) -> bool:
        return self.loc[RED] == self.start[GREEN] and self.loc[GREEN] == self.start[RED]

    def subtasks_done(self) -> int:
        return int(self.loc[GREEN] == self.start[RED]) + int(self.loc[RED] == self.start[GREEN])

    def oracle_subtask(self) -> str:
        red_goal, green_goal = self.start[GREEN], self.start[RED]
        empty = 3 - red_goal - green_goal  # the zone neither block started in
        if self.holding == RED:
            return f"place in zone {ZONES[red_goal if self.loc[GREEN] != red_goal else empty].lower()}"
        if self.holding == GREEN:
            return f"place in zone {ZONES[green_goal if self.loc[RED] != green_goal else empty].lower()}"
        if self.loc[GREEN] == green_goal:
            return "pick red block"  # green is done; red waits in the empty zone
        if self.loc[RED] == red_goal or self.loc[RED] != self.start[RED]:
            return "pick green block"  # red is done or parked in the empty zone
        return "pick red block"  # red first, to the empty zone
