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

from minigrid.core.constants import COLOR_NAMES, DIR_TO_VEC

from llmhrl.skills.base import Skill, SkillLibrary, SkillStatus

LEFT, RIGHT, FORWARD, PICKUP, DROP, TOGGLE, DONE = range(7)


class _Reach:
    """Breadth-first search tree over states ``cell * 4 + direction`` from one agent pose.

    ``first[c]`` is the BFS rank of the first state that faces cell ``c``, so the shortest plan
    to face any of a set of cells is read off in O(len(cells)). Turns are expanded before
    moving forward, as a plain early-exit BFS would, so the plans are the same.
    """

    __slots__ = ("start", "parent", "action", "order", "first")

    def __init__(self, cells, w: int, start: int, free: bytes):
        step = (1, w, -1, -w)  # DIR_TO_VEC as flat cell offsets: right, down, left, up
        n = len(cells) * 4
        parent = [-1] * n
        action = bytearray(n)
        parent[start] = start
        first = [-1] * len(cells)
        queue = [start]
        for rank, state in enumerate(queue):  # the list grows while read: a FIFO without deque
            cell, d = state >> 2, state & 3
            ahead = cell + step[d]
            if first[ahead] < 0:
                first[ahead] = rank
            base = cell << 2
            left, right = base | ((d - 1) & 3), base | ((d + 1) & 3)
            if parent[left] < 0:
                parent[left], action[left] = state, LEFT
                queue.append(left)
            if parent[right] < 0:
                parent[right], action[right] = state, RIGHT
                queue.append(right)
            if free[ahead]:
                fwd = (ahead << 2) | d
                if parent[fwd] < 0:
                    parent[fwd], action[fwd] = state, FORWARD
                    queue.append(fwd)
        self.start, self.parent, self.action, self.order, self.first = start, parent, action, queue, first

    def plan(self, goal_cells) -> list[int] | None:
        ranks = [self.first[c] for c in goal_cells if self.first[c] >= 0]
        if not ranks:
            return None
        state = self.order[min(ranks)]
        actions = []
        while state != self.start:
            actions.append(self.action[state])
            state = self.parent[state]
        return actions[::-1]


def _grid_cache(env) -> dict:
    """Per-grid planner state kept on the env: the non-wall cells (walls never change within an
    episode), an object index and the last search tree. A new grid rebuilds it."""
    grid = env.grid
    cache = env.__dict__.get("_llmhrl_plan")
    if cache is None or cache["grid"] is not grid:
        open_cells = [i for i, c in enumerate(grid.grid) if c is None or c.type != "wall"]
        cache = env._llmhrl_plan = {"grid": grid, "open": open_cells, "key": None, "reach": None,
                                    "index_key": None, "index": None}
    return cache


def _reach(env) -> _Reach:
    """The search tree for the env's current pose and cells. Envs that keep a ``grid_version``
    (bumped whenever a cell may change) get it cached: skills that fail without moving the
    agent (the common case under a random policy) reuse it instead of searching again."""
    grid = env.grid
    cells = grid.grid
    cache = _grid_cache(env)
    w = grid.width
    start = (int(env.agent_pos[1]) * w + int(env.agent_pos[0])) * 4 + int(env.agent_dir)
    version = getattr(env, "grid_version", None)
    key = (start, version)
    if version is None or cache["key"] != key:
        free = bytearray(len(cells))
        for i in cache["open"]:
            c = cells[i]
            free[i] = c is None or c.can_overlap()
        cache["key"], cache["reach"] = key, _Reach(cells, w, start, free)
    return cache["reach"]


def plan_to_face(env, targets: set[tuple[int, int]]) -> list[int] | None:
    """Shortest primitive action list that leaves the agent facing one of ``targets``."""
    if not targets:
        return None
    w = env.grid.width
    return _reach(env).plan([y * w + x for x, y in targets])


def reachable_cells(env) -> set[int]:
    """Flat indices (``y * width + x``) of the cells a path from the agent's pose reaches."""
    return {state >> 2 for state in _reach(env).order}


def find(env, obj_type: str, color: str, where=None) -> set[tuple[int, int]]:
    """Positions of the objects of this type and color (optionally filtered by ``where``)."""
    cache = _grid_cache(env)
    version = getattr(env, "grid_version", None)
    if version is None or cache["index_key"] != version:
        w, cells, index = env.grid.width, env.grid.grid, {}
        for i in cache["open"]:
            c = cells[i]
            if c is not None:
                index.setdefault((c.type, c.color), []).append((i % w, i // w, c))
        cache["index_key"], cache["index"] = version, index
    return {(x, y) for x, y, c in cache["index"].get((obj_type, color), ()) if where is None or where(c)}


class PlannerSkill(Skill):
    """A skill = target objects + final primitive action + success test.

    ``begin`` records the targets (``start``) and plans a shortest path to face the nearest; a
    skill ``applies`` when it has a plan. The completion test ``done`` holds when any of the
    targets reached its end state, whoever drove the agent there: the learned skills
    (:mod:`llmhrl.skills.learned`) run the same object with a policy instead of the plan.
    ``stuck`` says when the sub-task can no longer be completed by acting on."""

    verb = ""
    final_action: int | None = None

    def __init__(self, color: str, obj_type: str, budget: int = 64):
        super().__init__(f"{self.verb}:{color}:{obj_type}", budget)
        self.color, self.obj_type = color, obj_type
        self._plan: list[int] | None = None
        self.start: frozenset[tuple[int, int]] = frozenset()

    def precondition(self, env) -> bool:
        return True

    def targets(self, env) -> set[tuple[int, int]]:
        return find(env, self.obj_type, self.color)

    def done(self, env) -> bool:
        raise NotImplementedError

    def stuck(self, env, last_action: int | None) -> bool:
        return False

    @property
    def applies(self) -> bool:
        return self._plan is not None

    def begin(self, env) -> None:
        self._plan, self.start = None, frozenset()
        if not self.precondition(env):
            return
        self.start = frozenset(self.targets(env))
        plan = plan_to_face(env, self.start)
        if plan is not None:
            self._plan = plan + ([self.final_action] if self.final_action is not None else [])

    def act(self, env) -> int | SkillStatus:
        if self._plan is None:
            return SkillStatus.FAILURE
        if self._plan:
            return self._plan.pop(0)
        return SkillStatus.SUCCESS if self.done(env) else SkillStatus.FAILURE

    def _matches(self, obj) -> bool:
        return obj is not None and obj.type == self.obj_type and obj.color == self.color


class GoToObject(PlannerSkill):
    """Go to (face) the nearest object of this type and color."""

    verb = "goto"

    def done(self, env):
        return self._matches(env.grid.get(*env.front_pos))


class PickupObject(PlannerSkill):
    """Pick up the nearest reachable object of this type and color; needs empty hands."""

    verb = "pick"
    final_action = PICKUP

    def precondition(self, env):
        return env.carrying is None

    def done(self, env):
        return self._matches(env.carrying)

    def stuck(self, env, last_action):  # the wrong object in hand
        return env.carrying is not None and not self.done(env)


class OpenDoor(PlannerSkill):
    """Open a closed, unlocked door of this color."""

    verb = "open"
    final_action = TOGGLE

    def __init__(self, color: str, budget: int = 64):
        super().__init__(color, "door", budget)

    def targets(self, env):
        return find(env, "door", self.color, lambda d: not d.is_open and not d.is_locked)

    def done(self, env):
        return any(getattr(env.grid.get(x, y), "is_open", False) for x, y in self.start)


class UnlockDoor(OpenDoor):
    """Unlock a locked door of this color with the carried key (fails if the key is defective)."""

    verb = "unlock"

    def precondition(self, env):
        c = env.carrying
        return c is not None and c.type == "key" and c.color == self.color

    def targets(self, env):
        return find(env, "door", self.color, lambda d: d.is_locked)

    def stuck(self, env, last_action):  # a toggle left the target door locked: a defective key
        if last_action != TOGGLE or tuple(env.front_pos) not in self.start:
            return False
        front = env.grid.get(*env.front_pos)
        return front is not None and front.is_locked


class OpenBox(PlannerSkill):
    """Open a box of this color, revealing what it holds."""

    verb = "open"
    final_action = TOGGLE

    def __init__(self, color: str, budget: int = 64):
        super().__init__(color, "box", budget)

    def done(self, env):  # a target box was toggled away (replaced by its contents)
        return any(not self._matches(env.grid.get(x, y)) for x, y in self.start)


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
