"""The paper's prompts (Appendix "Prompt Design" and "MiniGrid Prompts").

A prompt is a preamble that names the agent and its skills, a few worked examples, then the
question::

    Goal: <l_goal_inst>
    So far: <l_traj>
    Question: Should I <l_skill>?
    Answer:

The preamble and the examples are configuration (``prompt:`` in ``conf/env/<env>.yaml``), one
set per environment. The batched form asks about every skill of one decision at once and wants
one ``<n>. Yes`` / ``<n>. No`` line per skill.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

# Part of every cache key: change it whenever the rendered text of a prompt changes.
TEMPLATE_VERSION = "paper-v2"


VERB_PHRASES = {"goto": "go to the", "pick": "pick up the", "unlock": "unlock the", "open": "open the"}


def skill_phrase(description: str) -> str:
    """``pick:green:key`` -> ``pick up the green key`` (MiniGrid's skills as English phrases)."""
    parts = description.split(":")
    if len(parts) == 1:
        return f"{parts[0]} the carried object"
    verb, *rest = parts
    return f"{VERB_PHRASES.get(verb, verb)} {' '.join(rest)}"


SKILL_TEXTS = {"paper": lambda s: s, "phrase": skill_phrase}


def skill_text(style: str):
    """How a skill is written in the questions and in ``So far:``: ``paper`` (the paper's
    ``pick:green:key``) or ``phrase`` ("pick up the green key")."""
    if style not in SKILL_TEXTS:
        raise ValueError(f"skill_text must be one of {', '.join(SKILL_TEXTS)}, got {style!r}")
    return SKILL_TEXTS[style]


def context(goal: str, traj: str, state: str = "") -> str:
    """``Goal:`` / ``So far:`` lines, and ``Observation:`` where the env captions its state."""
    lines = f"Goal: {goal}\nSo far: {traj}"
    return f"{lines}\nObservation: {state}" if state else lines


def question(goal: str, traj: str, skill: str, state: str = "") -> str:
    """One yes/no question in the appendix's format."""
    return f"{context(goal, traj, state)}\nQuestion: Should I {skill}?\nAnswer:"


@dataclass(frozen=True)
class Example:
    goal: str
    traj: str
    skill: str
    answer: str
    state: str = ""


@dataclass(frozen=True)
class PromptSet:
    """Preamble + few-shot examples of one environment, rendered into full prompts."""

    preamble: str
    examples: tuple[Example, ...]
    batched_instruction: str
    listed_skills: int = 5  # skills named in the preamble ("such as ..."), as in the appendix

    @classmethod
    def from_config(cls, cfg: Mapping) -> PromptSet:
        missing = [k for k in ("preamble", "examples", "batched_instruction") if k not in cfg]
        if missing:
            raise ValueError(f"the env's prompt config lacks {missing}; see conf/env/minigrid.yaml")
        examples = tuple(Example(str(e["goal"]), str(e.get("traj") or ""), str(e["skill"]),
                                 str(e["answer"]), str(e.get("state") or ""))
                         for e in cfg["examples"])
        return cls(str(cfg["preamble"]), examples, str(cfg["batched_instruction"]),
                   int(cfg.get("listed_skills", 5)))

    def with_skill_text(self, fn) -> PromptSet:
        """The same prompts with every skill of the examples (asked and done) written by ``fn``."""
        def traj(t: str) -> str:
            return ", ".join(fn(x) for x in t.split(", ")) if t else t

        examples = tuple(Example(e.goal, traj(e.traj), fn(e.skill), e.answer, e.state) for e in self.examples)
        return PromptSet(self.preamble, examples, self.batched_instruction, self.listed_skills)

    def header(self, skills: Sequence[str]) -> str:
        listed = ", ".join(f'"{s}"' for s in skills[: self.listed_skills])
        return self.preamble.strip().format(skills=listed)

    def shots(self) -> list[str]:
        return [question(e.goal, e.traj, e.skill, e.state) + f" {e.answer}" for e in self.examples]

    def render(self, goal: str, traj: str, skill: str, skills: Sequence[str], state: str = "") -> str:
        """The full per-skill prompt: preamble, examples, then the question."""
        return "\n\n".join([self.header(skills), *self.shots(), question(goal, traj, skill, state)])

    def render_batched(self, goal: str, traj: str, skills: Sequence[str], state: str = "") -> str:
        """One prompt asking about every skill of the decision."""
        shots = self.shots()
        listing = "\n".join(f"{i + 1}. Should I {s}?" for i, s in enumerate(skills))
        return "\n\n".join([
            self.header(skills), *shots,
            self.batched_instruction.strip().format(n=len(skills)),
            f"{context(goal, traj, state)}\nQuestions:\n{listing}\nAnswers:",
        ])
