"""Reading an LLM's answers: "Yes" / " yes." / "YES, because ..." / "No" parse, nothing else does.

Unparsed answers are never fatal: the caller counts them, logs them with their prompt and maps
them to a configured value.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence

_ANSWER = re.compile(r"^[\s\"'`*(\[]*(yes|no)\b", re.IGNORECASE)
_LINE = re.compile(r"^\s*(?:question\s*)?(\d+)\s*[.):\-]\s*(?:answer\s*:\s*)?[\"'*]*\s*(yes|no)\b",
                   re.IGNORECASE)


def parse_yes_no(text: str | None) -> bool | None:
    """True for yes, False for no, None when the text does not start with either word."""
    if not text:
        return None
    m = _ANSWER.match(text)
    return None if m is None else m.group(1).lower() == "yes"


def parse_batched(text: str | None, n: int) -> list[bool] | None:
    """``n`` answers from "1. Yes\\n2. No\\n...", or None unless every number 1..n is answered
    exactly once (the caller then falls back to one question per skill)."""
    if not text:
        return None
    found: dict[int, bool] = {}
    for line in text.splitlines():
        m = _LINE.match(line)
        if m:
            i = int(m.group(1))
            if i in found:
                return None
            found[i] = m.group(2).lower() == "yes"
    if sorted(found) != list(range(1, n + 1)):
        return None
    return [found[i] for i in range(1, n + 1)]


def soft_yes(top_logprobs: Sequence[dict] | None) -> float | None:
    """P(yes) from the first answer token's top log-probabilities: the probability mass of the
    tokens that read as "yes", normalised by the mass of "yes" and "no" tokens. None when the
    provider returned no log-probabilities or neither word is among them."""
    if not top_logprobs:
        return None
    yes = no = 0.0
    for entry in top_logprobs:
        word = parse_yes_no(str(entry.get("token", "")))
        if word is None:
            continue
        p = math.exp(float(entry["logprob"]))
        if word:
            yes += p
        else:
            no += p
    if yes + no == 0.0:
        return None
    return yes / (yes + no)
