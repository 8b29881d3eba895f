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
