"""The lambda schedule (paper Sec. 3.2): "The weight factor starts from lambda = 1 and is annealed
gradually until it reaches zero by the end of training", so the trained agent needs no LLM.

``end_frac`` < 1 lets the policy train its last updates without the prior, which is exactly the
deployment condition; ``end_frac=1.0`` is the paper's wording.
"""

from __future__ import annotations

import math

LAMBDA_KINDS = ("linear", "cosine", "exponential", "constant")


def lambda_at(progress: float, kind: str = "linear", start: float = 1.0, end: float = 0.0,
              end_frac: float = 0.8) -> float:
    """lambda as a function of training progress in [0, 1] (fraction of the env-step budget)."""
    x = min(max(progress / end_frac, 0.0), 1.0) if end_frac > 0 else 1.0
    if kind == "linear":
        w = 1.0 - x
    elif kind == "cosine":
        w = 0.5 * (1.0 + math.cos(math.pi * x))
    elif kind == "exponential":
        w = 0.0 if x >= 1.0 else 0.01 ** x
    elif kind == "constant":
        w = 1.0
    else:
        raise ValueError(f"unknown lambda schedule {kind!r}; use {', '.join(LAMBDA_KINDS)}")
    return end + (start - end) * w
