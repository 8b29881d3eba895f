"""A task of one's own, with its skills and a prior, added to llmhrl without editing it.

Switches: a corridor of ``length`` cells holds a red, a green and a blue switch. The goal names
two of them in order ("press the red switch then the blue switch"); pressing a switch out of
that order ends the episode unsolved. The skills are "press red switch", "press green switch"
and "press blue switch": each walks to its switch and presses it. The prior ``rule`` answers the
paper's question from a Python function: Yes to the first switch the goal names that is not
pressed yet.

Every part is registered with :mod:`llmhrl.registry`; the configs beside this file
(``conf/env/switches.yaml`` names this module as its ``plugin``) make them choosable:

    llmhrl train --config-dir conf env=switches task=switches method=llmxhrl prior=rule
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from llmhrl import registry
from llmhrl.envs.text import tokenize
from llmhrl.priors.base import PriorProvider, PriorQuery
from llmhrl.skills.base import Skill, SkillLibrary, SkillStatus

COLORS = ("red", "green", "blue")
LEFT, RIGHT, PRESS, WAIT = range(4)
VOCAB = ("<pad>", "<unk>", "press", "the", "switch", "then", *COLORS)


class SwitchesEnv(gym.Env):
    """The task: llmhrl's task interface is ``goal_text``, ``success``, ``goal_texts()``,
    ``oracle_subtask()``, ``tokenize()`` and ``vocab`` (``subtasks_done()`` for method=shaped)."""

    vocab = VOCAB
    goal_length = 7

    def __init__(self, length: int = 9, max_steps: int = 60):
        self.length, self.max_steps = int(length), int(max_steps)
        self.observation_space = spaces.Dict({
            "state": spaces.MultiDiscrete([self.length] * 4 + [3]),  # agent, 3 switches, pressed
            "goal_tokens": spaces.MultiDiscrete([len(VOCAB)] * self.goal_length),
        })
        self.action_space = spaces.Discrete(4)
        self.order, self.pressed, self.success = (0, 1), [], False

    @classmethod
    def goal_texts(cls) -> list[str]:
        return [cls.text(a, b) for a in range(3) for b in range(3) if a != b]

    @staticmethod
    def text(a: int, b: int) -> str:
        return f"press the {COLORS[a]} switch then the {COLORS[b]} switch"

    @classmethod
    def tokenize(cls, text: str, length: int | None = None) -> np.ndarray:
        return tokenize(text, VOCAB, length or cls.goal_length)

    def observe(self) -> dict:
        state = [self.agent, *self.where, len(self.pressed)]
        return {"state": np.array(state, dtype=np.int64), "goal_tokens": self.tokenize(self.goal_text)}

    def reset(self, *, seed: int | None = None, options=None):
        super().reset(seed=seed)
        self.where = [int(x) for x in self.np_random.choice(self.length, 3, replace=False)]
        self.order = tuple(int(x) for x in self.np_random.choice(3, 2, replace=False))
        self.goal_text = self.text(*self.order)
        self.agent, self.pressed, self.success, self.steps = int(self.np_random.integers(self.length)), [], False, 0
        return self.observe(), {"goal": self.goal_text}

    def step(self, action: int):
        self.steps += 1
        failed = False
        if action == LEFT:
            self.agent = max(0, self.agent - 1)
        elif action == RIGHT:
            self.agent = min(self.length - 1, self.agent + 1)
        elif action == PRESS and self.agent in self.where:
            color = self.where.index(self.agent)
            if color not in self.pressed:
                self.pressed.append(color)
                failed = tuple(self.pressed) != self.order[: len(self.pressed)]
        self.success = tuple(self.pressed) == self.order
        terminated = self.success or failed
        truncated = self.steps >= self.max_steps and not terminated
        return self.observe(), float(self.success), terminated, truncated, {"success": self.success}

    def subtasks_done(self) -> int:
        return sum(1 for i, c in enumerate(self.pressed) if i < 2 and self.order[i] == c)

    def oracle_subtask(self) -> str:
        nxt = self.order[min(len(self.pressed), 1)]
        return f"press {COLORS[nxt]} switch"


class Press(Skill):
    """Walk to the switch of ``color`` and press it."""

    def __init__(self, color: int, budget: int):
        super().__init__(f"press {COLORS[color]} switch", budget)
        self.color = color

    def act(self, env):
        if self.color in env.pressed:
            return SkillStatus.SUCCESS if self._pressed else SkillStatus.FAILURE
        target = env.where[self.color]
        if env.agent != target:
            return LEFT if env.agent > target else RIGHT
        self._pressed = True
        return PRESS

    def begin(self, env):
        self._pressed = False


class RulePrior(PriorProvider):
    """Answers from a Python function, not a language model: Yes to the first switch that the
    goal names and the trajectory has not pressed."""

    is_language_model = False
    name = "rule"

    def _answer(self, query: PriorQuery) -> np.ndarray:
        named = [c for c in query.goal.split() if c in COLORS]
        todo = [c for c in named if f"press {c} switch" not in query.done]
        return np.array([float(bool(todo) and s == f"press {todo[0]} switch") for s in query.skills])


registry.task("switches", f"{__name__}:SwitchesEnv", env="switches")


@registry.skills("switches")
def switches_skills(cfg):
    return SkillLibrary([Press(c, cfg.env.skill_budget) for c in range(3)], noop_action=WAIT)


@registry.prior("rule")
def rule_prior(cfg):
    return RulePrior()
