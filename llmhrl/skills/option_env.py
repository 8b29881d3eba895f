"""The high-level (option) environment: one action = one skill run to its end.

A step runs skill ``a`` until it hands control back and returns the SMDP transition of the
options framework: the reward of the primitive steps discounted within the option,
``R = sum_{i<k} gamma^i r_i``, and the option's duration ``k`` in primitive steps (the learner
discounts the next value by ``gamma^k`` or by ``gamma``, as ``learner.discount`` says). It also carries the language the prior needs: the
goal ``l_goal_inst`` and the trajectory ``l_traj``, the last two skills completed (paper,
Appendix "Prompt Design": "2 actions are sufficient").

Works over any gymnasium task whose unwrapped env has ``goal_text`` and ``success`` and whose
observation is a dict of integer arrays; the same code serves every environment.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from llmhrl.skills.base import SkillLibrary, SkillStatus


def format_traj(descriptions) -> str:
    """``l_traj`` as the prompt shows it: "pick:green:key, unlock:green:door"."""
    return ", ".join(descriptions)


class OptionEnv:
    """Semi-MDP over a skill library; counts primitive environment steps.

    ``time_obs`` adds the observation ``time``: [decisions left, primitive steps of this episode
    // 100 (capped)], so that a value function can tell a state with its limits near from the
    same state early on (a time limit that is part of the task; Pardo et al. 2018).
    """

    time_obs = False  # (class defaults: option envs pickled in older checkpoints lack them)
    episode_steps = 0
    TIME_STEP_BUCKET = 100

    def __init__(
        self,
        env: gym.Env,
        library: SkillLibrary,
        gamma: float = 0.99,
        max_decisions: int = 32,
        traj_len: int = 2,
        time_obs: bool = False,
    ):
        self.env, self.library = env, library
        self.time_obs = bool(time_obs)
        self.gamma, self.max_decisions, self.traj_len = gamma, max_decisions, traj_len
        self.env_steps = 0  # primitive steps over the env's lifetime: the figures' x-axis
        self.traj: list[int] = []
        self.traj_words: list[str] = []  # what each skill of traj did, in words
        self.decisions = 0
        self._obs: dict[str, np.ndarray] | None = None
        # An env with observe() can skip encoding the observations inside an option.
        self._lazy = hasattr(env.unwrapped, "observe")

    def __setstate__(self, state):
        self.__dict__.update(state)
        if "traj_words" not in state:  # a checkpoint written before skills reported outcomes
            self.traj_words = [self.library.descriptions[i] for i in self.traj]

    @property
    def n_actions(self) -> int:
        return len(self.library)

    @property
    def unwrapped(self):
        return self.env.unwrapped

    @property
    def goal(self) -> str:
        return self.unwrapped.goal_text

    @property
    def state_text(self) -> str:
        """The env's caption of its current state for the prior ("" where it has none)."""
        caption = getattr(self.unwrapped, "caption", None)
        return caption() if caption is not None else ""

    @property
    def l_traj(self) -> str:
        """The last skills completed, each as its description or, where the skill reports
        one, its outcome in the game's words ("picked up a silver saber")."""
        return format_traj(self.traj_words)

    @property
    def done_skills(self) -> tuple[str, ...]:
        """Descriptions of the skills of ``l_traj``."""
        return tuple(self.library.descriptions[i] for i in self.traj)

    def skill_tokens(self, length: int = 3) -> np.ndarray:
        """[n_skills, length] token ids of the skill descriptions, in the goal's vocabulary, so a
        policy can match a skill's words against the goal's."""
        return np.stack([self.unwrapped.tokenize(d.replace(":", " "), length)
                         for d in self.library.descriptions])

    @property
    def vocab_size(self) -> int:
        return len(self.unwrapped.vocab)

    def observation_spec(self) -> dict[str, tuple[tuple[int, ...], int | tuple[int, ...]]]:
        """key -> (shape, number of categories) of the integer observation arrays; a grid of
        multi-channel cells (rank >= 3) gives one count per channel."""
        spec = {}
        for key, space in self.env.observation_space.spaces.items():
            if isinstance(space, gym.spaces.Box) and len(space.shape) >= 3:
                high = space.high.reshape(-1, space.shape[-1]).max(0)
                spec[key] = (space.shape, tuple(int(h) + 1 for h in high))
            elif isinstance(space, gym.spaces.Box):
                spec[key] = (space.shape, int(space.high.max()) + 1)
            else:
                spec[key] = (space.shape, int(np.max(space.nvec)))
        spec["last_skills"] = ((self.traj_len,), self.n_actions + 1)
        if self.time_obs:
            spec["time"] = ((2,), self.max_decisions + 1)
        return spec

    def _observe(self, obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        last = np.full(self.traj_len, self.n_actions, dtype=np.int64)
        if self.traj:
            last[-len(self.traj) :] = self.traj
        if not self.time_obs:
            return {**obs, "last_skills": last}
        time = np.array([max(0, self.max_decisions - self.decisions),
                         min(self.max_decisions, self.episode_steps // self.TIME_STEP_BUCKET)], dtype=np.int64)
        return {**obs, "last_skills": last, "time": time}

    def _run(self, skill, env):
        """Run ``skill`` to its end; returns (discounted reward, duration, term, trunc, status)."""
        skill.begin(env)
        reward, k, discount = 0.0, 0, 1.0
        terminated = truncated = False
        status = None
        while True:
            out = skill.act(env)
            if isinstance(out, SkillStatus):
                status = out
                break
            if k >= skill.budget:
                status = SkillStatus.BUDGET
                break
            self._obs, r, terminated, truncated, _ = self.env.step(out)
            reward += discount * r
            discount *= self.gamma
            k += 1
            if terminated or truncated:
                status = SkillStatus.INTERRUPTED
                break
        if k == 0:  # a skill that ended without acting still spends one primitive step
            self._obs, r, terminated, truncated, _ = self.env.step(self.library.noop_action)
            reward += r
            k = 1
        return reward, k, terminated, truncated, status

    def reset(self, seed: int | None = None) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        obs, info = self.env.reset(seed=seed)
        self.traj, self.traj_words, self.decisions, self.episode_steps = [], [], 0, 0
        self._obs = obs
        return self._observe(obs), {"goal": self.goal, "l_traj": ""}

    def step(self, action: int):
        skill = self.library[int(action)]
        env = self.unwrapped
        lazy = self._lazy
        if lazy:
            env.defer_obs = True
        try:
            reward, k, terminated, truncated, status = self._run(skill, env)
        finally:
            if lazy:
                env.defer_obs = False
        if lazy:
            self._obs = env.observe()
        self.env_steps += k
        self.episode_steps += k
        self.decisions += 1
        if status is SkillStatus.SUCCESS:
            self.traj = (self.traj + [int(action)])[-self.traj_len :]
            words = getattr(skill, "outcome", None) or skill.description
            self.traj_words = (self.traj_words + [words])[-self.traj_len :]
        if self.decisions >= self.max_decisions and not terminated:
            truncated = True
        info = {
            "duration": k,
            "status": status.value,
            "success": bool(env.success),
            "goal": self.goal,
            "l_traj": self.l_traj,
        }
        return self._observe(self._obs), reward, terminated, truncated, info
