"""Goal text as token ids, so that a policy can read its goal without the LLM at deployment."""

from __future__ import annotations

import re
from collections.abc import Sequence

import numpy as np

_WORD = re.compile(r"[a-z]+")


def tokenize(text: str, vocab: Sequence[str], length: int) -> np.ndarray:
    """Text -> fixed-length int array over ``vocab`` (index 0 pads, 1 is unknown)."""
    index = {w: i for i, w in enumerate(vocab)}
    ids = [index.get(w, 1) for w in _WORD.findall(text.lower())][:length]
    out = np.zeros(length, dtype=np.int64)
    out[: len(ids)] = ids
    return out


class FixedGoal:
    """A task with one goal text in its own vocabulary (a mixin for the task envs): the goal
    texts the prior tools enumerate, and the goal's tokens for the policy."""

    goal: str = ""
    vocab: Sequence[str] = ()
    goal_length: int = 8

    @classmethod
    def goal_texts(cls) -> list[str]:
        return [cls.goal]

    @classmethod
    def tokenize(cls, text: str, length: int | None = None) -> np.ndarray:
        return tokenize(text, cls.vocab, length or cls.goal_length)
