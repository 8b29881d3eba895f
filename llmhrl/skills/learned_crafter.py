"""Learned Crafter skills: the pickaxe chain's five skills as frozen PPO policies.

``collect wood``, ``place table``, ``make wood pickaxe``, ``collect stone`` and ``make stone
pickaxe``, one policy each, seeing the 15x15 local semantic map around the player (material;
creature or the player's facing) and the inventory counts: the high-level policy's
observation without the goal, on a wider map (with the high level's 9x9 one, collect stone
wandered after stone out of view: 0.83 success, 30 steps where the planner takes 8). A
policy acts with the four moves and the one action its skill needs (``do``, ``place_table``,
``make_*``). What is not learned is what the planner skills also check, and is taken from
them: the precondition (materials, a pickaxe, a table in the world, a target some path
reaches) and the completion test (the skill's achievement counter goes up). So a learned
skill ends with SUCCESS, FAILURE (at once, from a missing precondition) or BUDGET, like the
planner skill it replaces; the other skills of the
library (the distractors) stay planner skills.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from pathlib import Path

import numpy as np
from crafter import objects as crafter_objects

from llmhrl.skills.base import Skill, SkillLibrary, SkillStatus, run_skill
from llmhrl.skills.crafter import ACTIONS, MOVES, CrafterSkill, _grid, crafter_skills
from llmhrl.skills.learned import FrozenPolicy, LoopEscape, load_policies
from llmhrl.skills.subtasks import SubtaskEpisodes

MOVE_ACTIONS = (ACTIONS["move_left"], ACTIONS["move_right"], ACTIONS["move_up"], ACTIONS["move_down"])


class CrafterSkillType:
    """A learnable Crafter skill: its planner description, action set and shaping target."""

    def __init__(self, name: str, description: str, final: str, target: str | None, radius: int,
                 fight: bool = False):
        self.name, self.description = name, description
        # ``fight``: also ``do`` (hit what it faces), so a skill that walks to a table can fight
        # off a zombie instead of being killed on the way
        self.actions = MOVE_ACTIONS + ((ACTIONS["do"],) if fight and final != "do" else ()) + (ACTIONS[final],)
        self.target, self.radius = target, radius  # reach within ``radius`` of a ``target`` cell

    def nearest(self, env) -> tuple[int, int] | None:
        """Offset (dx, dy) from the player to the nearest target cell, by :meth:`distance`'s
        metric (None: no target type, or none in the world)."""
        if self.target is None:
            return None
        xs, ys = np.nonzero(_grid(env.world, (self.target,)))
        if len(xs) == 0:
            return None
        px, py = env.player.pos
        dx, dy = xs - px, ys - py
        d = np.maximum(np.abs(dx), np.abs(dy)) if self.radius else np.abs(dx) + np.abs(dy)
        i = int(np.argmin(d))
        return int(dx[i]), int(dy[i])

    def distance(self, env, off: tuple[int, int] | None = ...) -> float | None:
        """Manhattan distance from the player to within ``radius`` of the nearest target
        cell, the shaping potential of pretraining (None: no target in the world). ``off``:
        :meth:`nearest`'s result where the caller has it already (one search per state)."""
        if off is ...:
            off = self.nearest(env)
        if off is None:
            return None
        dx, dy = abs(off[0]), abs(off[1])
        if self.radius:  # a station: within ``radius`` (Chebyshev), as crafter's nearby()
            return float(max(0, max(dx, dy) - self.radius))
        return float(max(0, dx + dy - 1))  # adjacent


CRAFTER_SKILL_TYPES: dict[str, CrafterSkillType] = {
    t.name: t for t in (
        CrafterSkillType("collect_wood", "collect wood", "do", "tree", 0),
        CrafterSkillType("place_table", "place table", "place_table", None, 0),
        CrafterSkillType("make_wood_pickaxe", "make wood pickaxe", "make_wood_pickaxe", "table", 1, fight=True),
        CrafterSkillType("collect_stone", "collect stone", "do", "stone", 0),
        CrafterSkillType("make_stone_pickaxe", "make stone pickaxe", "make_stone_pickaxe", "table", 1, fight=True),
    )
}


SKILL_VIEW = 15  # the skills' local map: wider than the high level's 9x9, since stone is often farther


# The offset to the nearest target cell (tree, stone, table), each axis clipped to +-TARGET_RANGE:
# the skills' compass. Without it a target out of the 15x15 view was a search: under the oracle's
# plan, 11 of 64 make stone pickaxe calls ran out of budget, 7 to 29 cells from the table, and
# the long episodes that followed ran into the night and its zombies.
TARGET_RANGE = 12
NO_TARGET = 2 * TARGET_RANGE + 1  # the category of "no target" (place table; none in the world)


def target_offset(env, stype: CrafterSkillType | None, off: tuple[int, int] | None = ...) -> np.ndarray:
    """[2] categories of the clipped offset to ``stype``'s nearest target (NO_TARGET where none);
    ``off``: :meth:`CrafterSkillType.nearest`'s result where the caller has it already."""
    if off is ...:
        off = stype.nearest(env) if stype is not None else None
    if off is None:
        return np.full(2, NO_TARGET, dtype=np.int64)
    return np.clip(np.asarray(off, dtype=np.int64), -TARGET_RANGE, TARGET_RANGE) + TARGET_RANGE


def crafter_obs(env, stype: CrafterSkillType | None = None, off: tuple[int, int] | None = ...
                ) -> dict[str, np.ndarray]:
    """A skill's observation: its local map, the inventory and its compass (``target``).
    Weights trained before the compass have no table for ``target`` and ignore it."""
    return {"map": env.local_map(SKILL_VIEW).astype(np.int64),
            "inventory": env.inventory_counts().astype(np.int64),
            "target": target_offset(env, stype, off)}


def crafter_obs_spec(env) -> dict:
    spaces = env.observation_space.spaces
    high = spaces["map"].high.reshape(-1, 2).max(0)
    return {"map": ((SKILL_VIEW, SKILL_VIEW, 2), tuple(int(h) + 1 for h in high)),
            "inventory": (spaces["inventory"].shape, int(spaces["inventory"].high.max()) + 1),
            "target": ((2,), NO_TARGET + 1)}


def fight_zombie(env) -> int | None:
    """The fight rule: with a zombie on a cell next to the player, ``do`` if the player faces
    it, else the move towards it (the zombie blocks the cell, so the move only turns the
    player); None with no zombie next to it. A rule, not learned: pretraining with zombies near
    the starts, night starts and a reward per zombie defeated left the skills walking on while
    a zombie hit them (2 zombies defeated in 300 episodes of a 30%-oracle high level)."""
    px, py = int(env.player.pos[0]), int(env.player.pos[1])
    world = env.world
    w, h = world.area
    facing = (int(env.player.facing[0]), int(env.player.facing[1]))
    for d in (facing, *(d for d in MOVES if d != facing)):  # the faced zombie first
        x, y = px + d[0], py + d[1]
        if 0 <= x < w and 0 <= y < h and isinstance(world[(x, y)][1], crafter_objects.Zombie):
            return ACTIONS["do"] if d == facing else MOVES[d]
    return None


class LearnedCrafterSkill(Skill):
    """A frozen policy behind a planner skill's precondition and completion test; with
    ``fight``, :func:`fight_zombie`'s rule acts instead of the policy while a zombie is next to
    the player."""

    def __init__(self, stype: CrafterSkillType, spec: CrafterSkill, policy: FrozenPolicy,
                 sample: bool = True, seed: int = 0, escape: int | None = 1, fight: bool = False):
        super().__init__(spec.description, spec.budget)
        self.stype, self.spec, self.policy, self.sample = stype, spec, policy, sample
        self.fight = bool(fight)
        self.rng = np.random.default_rng(seed)
        self.escape = LoopEscape(escape)
        self._reachable = False

    def begin(self, env) -> None:
        self.spec.begin(env)  # records the achievement counter
        self.escape.reset()
        self._reachable = self.spec.reachable(env)

    def act(self, env) -> int | SkillStatus:
        if self.spec.done(env):
            return SkillStatus.SUCCESS
        if self.spec.missing(env) or not self._reachable:
            return SkillStatus.FAILURE
        if self.fight:
            act = fight_zombie(env)
            if act is not None:
                return act
        obs = crafter_obs(env, self.stype)
        # the world moves on its own, so a return is to the same observation, not only the same pose
        key = (obs["map"].tobytes(), obs["inventory"].tobytes())
        return self.stype.actions[self.escape.act(self.policy.logits(obs), key, self.rng, self.sample)]


def learned_crafter_skills(directory: Path | str | None = None, budget: int = 120, sample: bool = True,
                           seed: int = 0, escape: int | None = 1, fight: bool = True) -> SkillLibrary:
    """The Crafter library of :func:`~llmhrl.skills.crafter.crafter_skills`, same order and
    descriptions, with the pickaxe chain's skills learned (``fight``: with the fight rule)."""
    pol = load_policies(directory, env="crafter")
    planner = crafter_skills(budget)
    by_desc = {t.description: t for t in CRAFTER_SKILL_TYPES.values()}
    skills = [LearnedCrafterSkill(by_desc[s.description], s, pol[by_desc[s.description].name], sample, seed,
                                  escape, fight)
              if s.description in by_desc else s for s in planner.skills]
    return SkillLibrary(skills, noop_action=planner.noop_action)


DAY = 300  # crafter's day: daylight is 1 - |cos(pi (step / 300 + 0.3))|**3, darkest at step 210
NIGHT_BALANCE = 10  # the world's balance rounds after a start's clock is set (crafter: one per 10 steps)


class CrafterSubtaskEnv(SubtaskEpisodes):
    """Episodes of one Crafter skill, started where the task's oracle would call it.

    ``reset`` draws a MakeStonePickaxe world and follows the oracle's plan with the planner
    skills until the oracle's next sub-task is this skill (for collect wood: at a random one
    of its calls), then makes a few random moves. With probability ``explore`` a sub-task of
    that prefix is instead a random other skill of the library (eat, drink, place stone...), as
    an exploring high level calls them: later in the day, with less health, farther from the
    trees and tables the oracle's plan stays near. With probability ``zombies`` one or two
    zombies are put on the grass nearby, and each health point lost costs ``damage_penalty``:
    without them the skills met zombies so rarely in pretraining that, under a high level,
    they kept walking into walls while zombies killed them (34 deaths in 60 episodes of a
    30%-oracle high level, against 2 with the planner skills). With probability ``night`` the
    world's clock starts at a random time of Crafter's 300-step day, and the world's own balance
    (more zombies in the dark) runs ``NIGHT_BALANCE`` rounds before the prefix: a learning high
    level's episodes run 150 steps and more, into the night, and that is where the skills died
    (under a 30%-oracle high level, 47 deaths in 200 episodes, at step 198 in the median, 35
    of them zombies). Each zombie the skill defeats earns ``defeat_reward``: a zombie that
    follows the player keeps hitting it through the high level's next skills, which a skill's
    own damage penalty does not see. Reaching that point costs a world and
    several planner skills, so each one starts ``reuse`` episodes (a copy each time, with
    its own random moves): the short skills (place table: one step) would otherwise spend
    nearly all their time generating worlds. Reward: 1 when the achievement counter goes
    up, plus ``defeat_reward`` per zombie defeated, minus ``death_penalty`` on dying (stone lies
    by lava, and a skill that walks into it ends the whole task), plus potential-based shaping on the distance to the nearest target
    material (a training signal only). An episode ends on success, death or after ``budget``
    steps.
    """

    def __init__(self, stype: CrafterSkillType, make_env: Callable, planner: SkillLibrary, budget: int = 120,
                 shaping: float = 0.02, step_cost: float = 0.0, task: str = "make_stone_pickaxe",
                 reuse: int = 4, death_penalty: float = 1.0, explore: float = 0.0, zombies: float = 0.0,
                 damage_penalty: float = 0.0, night: float = 0.0, defeat_reward: float = 0.0):
        self.stype, self.planner, self.budget, self.reuse = stype, planner, budget, reuse
        self.night, self.defeat_reward = night, defeat_reward
        self._defeats = 0
        self.explore, self.zombies, self.damage_penalty = explore, zombies, damage_penalty
        self._health = 0
        self._near: tuple[int, int] | None = None  # the current state's nearest target offset
        self.death_penalty = death_penalty
        self._snapshot, self._uses = None, 0
        self.shaping, self.step_cost = shaping, step_cost
        self.task_env = make_env(task)
        self.task_env.unwrapped.defer_obs = True  # the policy sees crafter_obs, not the task's observation
        self.rng = np.random.default_rng(0)
        self.env_steps, self.decisions = 0, 0
        self._phi = 0.0
        self._spec = planner[planner.index[stype.description]]

    @property
    def env(self):
        return self.task_env.unwrapped

    @property
    def n_actions(self) -> int:
        return len(self.stype.actions)

    def description(self) -> str:
        return self.stype.description

    def _obs(self):
        return crafter_obs(self.env, self.stype, self._near)

    def _try_start(self) -> bool:
        if self._snapshot is not None and self._uses < self.reuse:
            self._uses += 1
            self.task_env = copy.deepcopy(self._snapshot)
            return self._perturb()
        if not self._play_to_skill():
            return False
        self._snapshot, self._uses = copy.deepcopy(self.task_env), 1
        return self._perturb()

    def _perturb(self) -> bool:
        env = self.env
        for _ in range(int(self.rng.integers(0, 6))):
            env.step(int(MOVE_ACTIONS[self.rng.integers(4)]))
        if self.zombies > 0 and self.rng.random() < self.zombies:
            self._add_zombies(int(self.rng.integers(1, 3)))
        spec = self._spec
        spec.begin(env)
        self._health = env.player.health
        self._defeats = env.achievements["defeat_zombie"]
        self._near = self.stype.nearest(env)  # the start's compass and shaping potential
        return not spec.missing(env) and not spec.done(env) and env.player.health > 0

    def _add_zombies(self, n: int) -> None:
        """Zombies on free grass 2-5 cells from the player: the high level's long episodes
        meet them often (at night above all), the oracle-plan starts hardly ever."""
        world, (px, py) = self.env.world, self.env.player.pos
        cells = [(x, y) for x in range(px - 5, px + 6) for y in range(py - 5, py + 6)
                 if 2 <= max(abs(x - px), abs(y - py)) and world[(x, y)] == ("grass", None)]
        for i in self.rng.permutation(len(cells))[:n]:
            world.add(crafter_objects.Zombie(world, cells[i], self.env.player))

    def _set_clock(self, step: int) -> None:
        """The world's clock at ``step`` (its daylight follows), then crafter's own balance of
        every chunk ``NIGHT_BALANCE`` times, as that many rounds of 10 steps would have run it:
        in the dark, zombies spawn on the grass at least 6 cells away."""
        game = self.task_env.unwrapped.game
        game._step = step
        game._update_time()
        for _ in range(NIGHT_BALANCE):
            for chunk, objs in game.world.chunks.items():
                game._balance_chunk(chunk, objs)

    def _play_to_skill(self) -> bool:
        """A fresh world played along the oracle's plan up to a call of this skill."""
        self._snapshot = None
        env = self.env
        self.task_env.reset(seed=int(self.rng.integers(2**31 - 1)))
        if self.night > 0 and self.rng.random() < self.night:
            self._set_clock(int(self.rng.integers(DAY)))
        want = self.stype.description
        skip = int(self.rng.integers(0, 3)) if want == "collect wood" else 0
        others = [d for d in self.planner.descriptions if d != want]
        for _ in range(24):
            explore = self.explore > 0 and self.rng.random() < self.explore
            sub = others[int(self.rng.integers(len(others)))] if explore else env.oracle_subtask()
            if sub == want:
                if skip == 0:
                    break
                skip -= 1
            status, _ = run_skill(self.planner[self.planner.index[sub]], env)
            if env.player.health <= 0 or (status is not SkillStatus.SUCCESS and not explore):
                return False
        else:
            return False
        return True

    def _potential(self) -> float:
        d = self.stype.distance(self.env, self._near)
        return 0.0 if d is None else -self.shaping * d

    def step(self, action: int):
        env = self.env
        env.step(int(self.stype.actions[int(action)]))
        # one search of the world per step, for the compass and the shaping potential both
        self._near = self.stype.nearest(env)
        success = self._spec.done(env)
        dead = env.player.health <= 0
        lost, self._health = max(0, self._health - env.player.health), env.player.health
        defeats, self._defeats = env.achievements["defeat_zombie"] - self._defeats, env.achievements["defeat_zombie"]
        reward = (self._reward(success, success or dead) - (self.death_penalty if dead else 0.0)
                  - self.damage_penalty * lost + self.defeat_reward * defeats)
        terminated = success or dead
        truncated = not terminated and self.decisions >= self.budget
        return crafter_obs(env, self.stype, self._near), reward, terminated, truncated, {"duration": 1, "success": success}

    # -- for evaluation beside the planner ---------------------------------------------------
    def learned_skill(self, policy: FrozenPolicy, budget: int, sample: bool, seed: int,
                      escape: int | None = 1) -> Skill:
        spec = crafter_skills(budget)[self.planner.index[self.stype.description]]
        return LearnedCrafterSkill(self.stype, spec, policy, sample, seed, escape)

    def planner_skill(self) -> Skill:
        return crafter_skills(self._spec.budget)[self.planner.index[self.stype.description]]

