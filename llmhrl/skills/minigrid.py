"""MiniGrid skills executed by a planner over the full grid (paper Sec. 4.1).

GoToObject, PickupObject, UnlockDoor and OpenBox, conditioned on object type and color, plus
OpenDoor (KeyCorridor v1's closed side doors) and Drop. Descriptions follow the paper's
appendix prompts: ``goto:blue:box``, ``pick:green:key``, ``unlock:green:door``.

Each skill plans a shortest path with a breadth-first search over (x, y, direction) to a pose
that faces its target, then acts. It fails at once when its target is absent or unreachable or
its precondition does not hold (hands full, no matching key, door already open); a wrong
(defective) key makes the final toggle fail, which the skill detects and reports.
"""

from __future__ import annotations

from collections import deque

from minigrid.core.constants import COLOR_NAMES, DIR_TO_VEC

from llmhrl.skills.base import Skill, SkillLibrary, SkillStatus

LEFT, RIGHT, FORWARD, PICKUP, DROP, TOGGLE, DONE = range(7)


def plan_to_face(env, targets: set[tuple[int, int]]) -> list[int] | None:
    """Shortest primitive action list that leaves the agent facing one of ``targets``.

    Breadth-first search over states ``(cell * 4 + direction)`` with flat parent arrays.
    """
    if not targets:
        return None
    cells = env.grid.grid
    w = env.grid.width
    free = [c is None or c.can_overlap() for c in cells]
    goal = [False] * len(cells)
    for x, y in targets:
        goal[y * w + x] = True
    step = [1, w, -1, -w]  # DIR_TO_VEC as flat cell offsets: right, down, left, up
    start = (int(env.agent_pos[1]) * w + int(env.agent_pos[0])) * 4 + int(env.agent_dir)
    parent = {start: (-1, -1)}
    queue = deque([start])
    while queue:
        state = queue.popleft()
        cell, d = divmod(state, 4)
        ahead = cell + step[d]
        if goal[ahead]:
            actions = []
            while state != start:
                state, a = parent[state]
                actions.append(a)
            return actions[::-1]
        for nxt, a in ((cell * 4 + (d - 1) % 4, LEFT), (cell * 4 + (d + 1) % 4, RIGHT),
                       (ahead * 4 + d if free[ahead] else -1, FORWARD)):
            if nxt >= 0 and nxt not in parent:
                parent[nxt] = (state, a)
                queue.append(nxt)
    return None


def find(env, obj_type: str, color: str, where=None) -> set[tuple[int, int]]:
    """Positions of the objects of this type and color (optionally filtered by ``where``)."""
    w = env.grid.width
    return {
        (i % w, i // w)
        for i, c in enumerate(env.grid.grid)
        if c is not None and c.color == color and c.type == obj_type and (where is None or where(c))
    }


class PlannerSkill(Skill):
    """A skill = target objects + final primitive action + success test."""

    verb = ""
    final_action: int | None = None

    def __init__(self, color: str, obj_type: str, budget: int = 64):
        super().__init__(f"{self.verb}:{color}:{obj_type}", budget)
        self.color, self.obj_type = color, obj_type
        self._plan: list[int] | None = None
        self._target = None

    def precondition(self, env) -> bool:
        return True

    def targets(self, env) -> set[tuple[int, int]]:
        return find(env, self.obj_type, self.color)

    def done(self, env) -> bool:
        raise NotImplementedError

    def begin(self, env) -> None:
        self._plan = None
        if not self.precondition(env):
            return
        plan = plan_to_face(env, self.targets(env))
        if plan is not None:
            self._plan = plan + ([self.final_action] if self.final_action is not None else [])
            self._target = env.grid.get(*self._facing_after(env, plan))

    def _facing_after(self, env, plan):
        x, y, d = int(env.agent_pos[0]), int(env.agent_pos[1]), int(env.agent_dir)
        for a in plan:
            if a == LEFT:
                d = (d - 1) % 4
            elif a == RIGHT:
                d = (d + 1) % 4
            else:
                x, y = x + DIR_TO_VEC[d][0], y + DIR_TO_VEC[d][1]
        return x + DIR_TO_VEC[d][0], y + DIR_TO_VEC[d][1]

    def act(self, env) -> int | SkillStatus:
        if self._plan is None:
            return SkillStatus.FAILURE
        if self._plan:
            return self._plan.pop(0)
        return SkillStatus.SUCCESS if self.done(env) else SkillStatus.FAILURE


class GoToObject(PlannerSkill):
    """Go to (face) the nearest object of this type and color."""

    verb = "goto"

    def done(self, env):
        return env.grid.get(*env.front_pos) is self._target


class PickupObject(PlannerSkill):
    """Pick up the nearest reachable object of this type and color; needs empty hands."""

    verb = "pick"
    final_action = PICKUP

    def precondition(self, env):
        return env.carrying is None

    def done(self, env):
        return env.carrying is self._target


class OpenDoor(PlannerSkill):
    """Open a closed, unlocked door of this color."""

    verb = "open"
    final_action = TOGGLE

    def __init__(self, color: str, budget: int = 64):
        super().__init__(color, "door", budget)

    def targets(self, env):
        return find(env, "door", self.color, lambda d: not d.is_open and not d.is_locked)

    def done(self, env):
        return self._target.is_open


class UnlockDoor(OpenDoor):
    """Unlock a locked door of this color with the carried key (fails if the key is defective)."""

    verb = "unlock"

    def precondition(self, env):
        c = env.carrying
        return c is not None and c.type == "key" and c.color == self.color

    def targets(self, env):
        return find(env, "door", self.color, lambda d: d.is_locked)


class OpenBox(PlannerSkill):
    """Open a box of this color, revealing what it holds."""

    verb = "open"
    final_action = TOGGLE

    def __init__(self, color: str, budget: int = 64):
        super().__init__(color, "box", budget)

    def done(self, env):
        return env.grid.get(*env.front_pos) is not self._target


class Drop(Skill):
    """Drop the carried object on a free cell next to the agent."""

    def __init__(self, budget: int = 8):
        super().__init__("drop", budget)
        self._plan: list[int] | None = None

    def begin(self, env):
        self._plan = None
        if env.carrying is None:
            return
        x, y = int(env.agent_pos[0]), int(env.agent_pos[1])
        for turns in range(4):
            d = (int(env.agent_dir) + turns) % 4
            if env.grid.get(x + DIR_TO_VEC[d][0], y + DIR_TO_VEC[d][1]) is None:
                self._plan = [RIGHT] * turns + [DROP]
                return

    def act(self, env):
        if self._plan is None:
            return SkillStatus.FAILURE
        if self._plan:
            return self._plan.pop(0)
        return SkillStatus.SUCCESS if env.carrying is None else SkillStatus.FAILURE


def minigrid_skills(colors=COLOR_NAMES, budget: int = 64) -> SkillLibrary:
    """The MiniGrid skill library, the same for every task."""
    skills: list[Skill] = []
    for color in colors:
        skills += [GoToObject(color, t, budget) for t in ("ball", "box", "key")]
        skills += [PickupObject(color, t, budget) for t in ("ball", "box", "key")]
        skills += [OpenDoor(color, budget), UnlockDoor(color, budget), OpenBox(color, budget)]
    skills.append(Drop())
    return SkillLibrary(skills, noop_action=DONE)
