"""The simulated prior: NOT a language model.

It answers "Yes" exactly for the task's oracle sub-task and "No" otherwise, then flips each
answer with probability ``error_rate``. Flips are a deterministic function of the question and
the seed, so, like a cached LLM, the same question always gets the same answer. It exists for
controlled studies of how good a prior must be and for offline demonstrations; results that use
it are labeled ``simulated(error_rate=...)`` and never as an LLM's.
"""

from __future__ import annotations

import hashlib

import numpy as np

from llmhrl.priors.base import PriorProvider, PriorQuery


def check_error_rate(rate) -> None:
    """``prior.error_rate`` is the chance that an answer is flipped: a number in [0, 1]."""
    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not 0 <= rate <= 1:
        raise ValueError(f"prior.error_rate must be a number in [0, 1] (the chance that an answer is "
                         f"flipped), got {rate!r}")


class SimulatedPrior(PriorProvider):
    is_language_model = False
    needs_oracle = True

    def __init__(self, error_rate: float = 0.0, seed: int = 0):
        super().__init__()
        check_error_rate(error_rate)
        self.error_rate, self.seed = float(error_rate), int(seed)
        self.name = f"simulated(error_rate={self.error_rate:g})"

    def _flip(self, *parts: str) -> bool:
        digest = hashlib.blake2b("\x1f".join((str(self.seed), *parts)).encode(), digest_size=8)
        return int.from_bytes(digest.digest(), "little") / 2**64 < self.error_rate

    def _answer(self, query: PriorQuery) -> np.ndarray:
        if query.oracle is None:
            raise RuntimeError("the simulated prior needs the task's oracle sub-task")
        truth = np.array([s == query.oracle for s in query.skills], dtype=np.float32)
        flips = np.array(
            [self._flip(query.goal, query.traj, query.oracle, s) for s in query.skills], dtype=bool
        )
        return np.where(flips, 1.0 - truth, truth)