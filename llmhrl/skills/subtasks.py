"""Sub-task episodes for pretraining the learned skills (``llmhrl skills pretrain``): each skill
type's own episodes, started from states of the tasks, with a shaped reward. They speak the
option env's protocol, so the high-level learner's collector runs them; nothing here is used
when a trained agent acts."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from minigrid.core.constants import COLOR_NAMES

from llmhrl.skills.base import Skill, SkillLibrary, SkillStatus, run_skill
from llmhrl.skills.learned import FrozenPolicy, LearnedSkill, SkillType, skill_obs
from llmhrl.skills.minigrid import PlannerSkill, find, plan_to_face, reachable_cells


class SubtaskEpisodes:
    """What the sub-task episodes of every env share: the option env's protocol (``reset`` /
    ``step`` / ``env_steps``, ``info["duration"]`` and ``info["success"]``), so the high-level
    learner's collector runs them. Subclasses draw a start (``_try_start``, False to draw again)
    and give the observation and the shaping potential."""

    rng: np.random.Generator
    env_steps = 0
    decisions = 0  # steps of the current episode
    _phi = 0.0

    def reset(self, seed: int | None = None):
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        while not self._try_start():
            pass
        self.decisions = 0
        self._phi = self._potential()
        return self._obs(), {}

    def _reward(self, success: bool, ended: bool) -> float:
        """1 on success minus the step cost, plus the change of the shaping potential."""
        phi = 0.0 if ended else self._potential()
        reward = (1.0 if success else 0.0) - self.step_cost + (phi - self._phi)
        self._phi = phi
        self.env_steps += 1
        self.decisions += 1
        return reward

    def _try_start(self) -> bool:  # pragma: no cover - abstract
        raise NotImplementedError

    def _obs(self):  # pragma: no cover - abstract
        raise NotImplementedError

    def _potential(self) -> float:  # pragma: no cover - abstract
        raise NotImplementedError


class SubtaskEnv(SubtaskEpisodes):
    """Episodes of one skill type, started from states of the MiniGrid tasks.

    ``reset`` draws a task layout, advances it along the oracle's plan for a random number of
    sub-tasks (so that keys are held, doors open, rooms reachable, as the high level will meet
    them) and a few random moves, then draws a target the skill can reach (any type and color
    of its objects). With probability ``explore`` each sub-task of that prefix is instead a
    random skill of the library (run by the planner), as an exploring high level calls them:
    defective keys picked up and dropped, the wrong rooms opened. With probability ``roam`` the
    start is then moved where a wandering high level leaves the agent (:meth:`_roam`: doors
    opened, the agent anywhere it can walk to). The reward is the manual
    one: 1 on completion, minus a small cost per step, plus potential-based shaping on the
    planner's distance to the target (a training signal only: the policy never sees the
    distance). An episode ends on completion, on a
    failure test, or after ``budget`` steps.

    ``make_env(task)`` builds a task env; ``planner`` is the planner skill library that runs
    the oracle's plan. Speaks the option env's protocol (``reset``/``step``/``env_steps``,
    ``info["duration"]`` and ``info["success"]``) so the high-level learner's collector runs it.
    """

    roam = 0.0  # (the class default: sub-task envs pickled in older checkpoints lack it)

    def __init__(self, stype: SkillType, make_env: Callable, planner: SkillLibrary, budget: int = 64,
                 shaping: float = 0.05, step_cost: float = 0.0, tasks: tuple[str, ...] | None = None,
                 explore: float = 0.0, roam: float = 0.0):
        self.stype, self.planner, self.budget, self.explore = stype, planner, budget, explore
        self.roam = roam
        self.shaping, self.step_cost = shaping, step_cost
        self.tasks = tuple(tasks or stype.tasks)
        self.envs = {t: make_env(t) for t in self.tasks}
        for e in self.envs.values():  # the policy sees skill_obs: no step needs the task's own observation
            e.unwrapped.defer_obs = True
        self.rng = np.random.default_rng(0)
        self.env_steps, self.decisions = 0, 0
        self.env = None
        self.skill: PlannerSkill | None = None  # this episode's skill (targets, tests)
        self._phi = 0.0

    @property
    def n_actions(self) -> int:
        return len(self.stype.actions)

    # -- episode start ---------------------------------------------------------------------
    def _run_planner(self, env, description: str) -> bool:
        return run_skill(self.planner[self.planner.index[description]], env)[0] is SkillStatus.SUCCESS

    def _try_start(self) -> bool:
        t = self.stype
        task = self.tasks[int(self.rng.integers(len(self.tasks)))]
        env = self.envs[task].unwrapped
        env.reset(seed=int(self.rng.integers(2**31)))
        env.max_steps = 10**9  # the sub-task episode has its own budget
        # The oracle's plan for a random number of sub-tasks; the unlock skill needs the key
        # in hand, so its episodes follow the plan until a key of a locked door is carried.
        # With ``explore``, random skills are interleaved (they do not count towards n).
        n, done_subtasks = int(self.rng.integers(0, 4)), 0
        def holding():  # a working key of a locked door (not a defective one an explored pick took)
            c = env.carrying
            return (c is not None and c.type == "key" and not getattr(c, "defective", False)
                    and bool(find(env, "door", c.color, lambda d: d.is_locked)))

        for _ in range(16):
            if (t.name == "unlock" and holding()) or (t.name != "unlock" and done_subtasks >= n):
                break
            explore = self.explore > 0 and self.rng.random() < self.explore
            sub = (self.planner.descriptions[int(self.rng.integers(len(self.planner)))] if explore
                   else env.oracle_subtask())
            goal_obj, env.goal_obj = env.goal_obj, None  # reaching the goal must not end the task
            ok = self._run_planner(env, sub)
            env.goal_obj = goal_obj
            if explore:
                continue
            if not ok:
                break
            done_subtasks += 1
        env.goal_obj = None
        if t.name == "unlock" and not holding():
            return False
        if t.name == "pick" and env.carrying is not None and not self._run_planner(env, "drop"):
            return False
        for _ in range(int(self.rng.integers(0, 9))):  # a few random moves: varied poses
            env.step(int(self.rng.integers(3)))
        if self.roam > 0 and self.rng.random() < self.roam:
            self._roam(env)
        # a target the skill can reach: any of its object types and colors present
        choices = []
        for obj in t.objects:
            for color in COLOR_NAMES:
                skill = t.make(color, obj, self.budget)
                skill.begin(env)  # applies: precondition and a reachable target; not yet faced
                if skill.applies and plan_to_face(env, skill.start) and not skill.done(env):
                    choices.append(skill)
        if not choices:
            return False
        self.skill = choices[int(self.rng.integers(len(choices)))]
        self.env = env
        return True

    def _roam(self, env) -> None:
        """Where a high level that has wandered for a while leaves the agent: each closed,
        unlocked door open with probability 1/2, the agent on a random empty cell it can
        walk to, facing a random way (so paths from room to room, past open doors)."""
        for c in env.grid.grid:
            if c is not None and c.type == "door" and not c.is_open and not c.is_locked and self.rng.random() < 0.5:
                c.is_open = True
        env.grid_version += 1
        w, cells = env.grid.width, env.grid.grid
        empty = sorted(i for i in reachable_cells(env) if cells[i] is None)  # through the doors just opened
        i = empty[int(self.rng.integers(len(empty)))]
        env.agent_pos = (i % w, i // w)
        env.agent_dir = int(self.rng.integers(4))

    # -- for evaluation beside the planner ---------------------------------------------------
    def description(self) -> str:
        return self.skill.description

    def learned_skill(self, policy: FrozenPolicy, budget: int, sample: bool, seed: int,
                      escape: int | None = 1) -> Skill:
        return LearnedSkill(self.stype.make(self.skill.color, self.skill.obj_type, budget), policy, sample, seed,
                            escape)

    def planner_skill(self) -> Skill:
        return self.planner[self.planner.index[self.description()]]

    # -- stepping --------------------------------------------------------------------------
    def _obs(self):
        return skill_obs(self.env, self.skill)

    def _potential(self) -> float:
        plan = plan_to_face(self.env, self.skill.start)
        if plan is None:
            return 0.0
        return -self.shaping * (len(plan) + (self.skill.final_action is not None))

    def step(self, action: int):
        env, skill = self.env, self.skill
        prim = self.stype.actions[int(action)]
        env.step(prim)
        success = skill.done(env)
        failed = not success and skill.stuck(env, prim)
        reward = self._reward(success, success or failed)
        terminated = success or failed
        truncated = not terminated and self.decisions >= self.budget
        info = {"duration": 1, "success": success}
        return self._obs(), reward, terminated, truncated, info
