"""The skill interface shared by planner skills and (later) learned skills.

Paper Sec. 3.1: skills "must be accompanied by a simple description in natural language" and
"must also be able to detect sub-task completion to switch control back to the high-level
policy". A skill here is a small closed-loop controller: :meth:`Skill.begin` is called once when
the high level picks it, then :meth:`Skill.act` is called before every primitive step and returns
either the next primitive action or a terminal :class:`SkillStatus`.
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from typing import Any


class SkillStatus(enum.Enum):
    """How a skill handed control back to the high level."""

    SUCCESS = "success"  # the sub-task is done
    FAILURE = "failure"  # impossible from the current state (no target, wrong key, hands full)
    BUDGET = "budget"  # ran out of its primitive-step budget
    INTERRUPTED = "interrupted"  # the episode ended (task solved or time limit) mid-skill


class Skill:
    """A language-described skill, e.g. ``pick:green:key`` (verb:color:object)."""

    def __init__(self, description: str, budget: int = 64):
        self.description = description
        self.budget = budget

    def begin(self, env: Any) -> None:
        """Called when the high level selects the skill."""

    def act(self, env: Any) -> int | SkillStatus:
        """Next primitive action, or the status with which the skill ends."""
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.description!r})"


class SkillLibrary:
    """An ordered set of skills: the high-level action ``i`` runs ``skills[i]``.

    ``noop_action`` is the primitive action spent by a skill that ends without acting, so every
    high-level decision costs at least one primitive step (and no loop of impossible skills is
    free on the x-axis of the figures).
    """

    def __init__(self, skills: Sequence[Skill], noop_action: int):
        self.skills = list(skills)
        self.noop_action = noop_action
        self.descriptions = [s.description for s in self.skills]
        self.index = {d: i for i, d in enumerate(self.descriptions)}
        if len(self.index) != len(self.skills):
            raise ValueError("skill descriptions must be unique")

    def __len__(self) -> int:
        return len(self.skills)

    def __getitem__(self, i: int) -> Skill:
        return self.skills[i]


def run_skill(skill: Skill, env: Any) -> tuple[SkillStatus, int]:
    """Run ``skill`` to its end on a bare env, as the option env does (ask for an action, then
    check the budget): its status and the primitive steps it took."""
    skill.begin(env)
    k = 0
    while True:
        out = skill.act(env)
        if isinstance(out, SkillStatus):
            return out, k
        if k >= skill.budget:
            return SkillStatus.BUDGET, k
        env.step(out)
        k += 1
