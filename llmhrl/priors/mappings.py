"""How a prior's answers become the paper's ``F`` (``prior.answers``): one map per decision, from
the answers the provider gives (a language model's P(yes) per skill, or a stand-in's F) to the F
that ``p_CS = log_softmax(F)`` reads.

The map is applied after the provider (and so after its disk cache and the shipped answers, which
store P(yes)): every map is served by the same cached answers, and a new map asks the model
nothing new.

``prior.answers`` is ``NAME`` or ``NAME:PARAM``:

- ``soft``: ``F = P(yes)`` (the default);
- ``hard:T``: ``F = 1`` where ``P(yes) > T``, else 0 (the paper's binary answers; T = 0.5);
- ``topk:K``: ``F = 1`` for the K skills of highest P(yes), 0 for the rest (the paper's binary F
  with its 1-nat contrast, for a model whose hard answers at 0.5 are nearly all No; ties at the
  cut broken by skill order);
- ``zscore:S``: ``F = S * (P - mean) / std`` within the decision (0 where every answer is the
  same; S = 1).

A new map is a function added with :func:`register`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

MAPS: dict[str, tuple[Callable[[np.ndarray, float], np.ndarray], float | None, Callable[[float], bool], str]] = {}


def register(name: str, default: float | None = None, valid: Callable[[float], bool] = lambda _: True,
             what: str = ""):
    """Add a map ``fn(p, param) -> F`` under ``name`` (``default``: its parameter when none is
    given, None for a map without one; ``valid``: which parameters it takes, said by ``what``)."""

    def add(fn):
        MAPS[name] = (fn, default, valid, what)
        return fn

    return add


@register("soft")
def _soft(p: np.ndarray, _: float | None) -> np.ndarray:
    return p


@register("hard", 0.5, lambda t: 0.0 <= t < 1.0, "a threshold in [0, 1)")
def _hard(p: np.ndarray, threshold: float) -> np.ndarray:
    return (p > threshold).astype(np.float32)


@register("topk", 3, lambda k: k >= 1 and float(k).is_integer(), "a whole number of skills, 1 or more")
def _topk(p: np.ndarray, k: float) -> np.ndarray:
    F = np.zeros(len(p), dtype=np.float32)
    F[np.argsort(-p, kind="stable")[: int(k)]] = 1.0
    return F


@register("zscore", 1.0, lambda s: s > 0, "a scale above 0")
def _zscore(p: np.ndarray, scale: float) -> np.ndarray:
    std = float(np.std(p))
    if std < 1e-12:
        return np.zeros(len(p), dtype=np.float32)
    return (scale * (p - np.mean(p)) / std).astype(np.float32)


class BadAnswerMap(ValueError):
    pass


@dataclass(frozen=True)
class AnswerMap:
    """A parsed ``prior.answers``."""

    name: str
    param: float | None

    @property
    def spec(self) -> str:
        return self.name if self.param is None else f"{self.name}:{_num(self.param)}"

    @property
    def tag(self) -> str:
        """What run directories and prior names add for it: nothing for ``soft``, else
        ``topk3``, ``hard0.5``, ``zscore1``."""
        return "" if self.name == "soft" else f"{self.name}{_num(self.param) if self.param is not None else ''}"

    def __call__(self, p: np.ndarray) -> np.ndarray:
        fn = MAPS[self.name][0]
        return np.asarray(fn(np.asarray(p, dtype=np.float64), self.param), dtype=np.float32)


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else str(x)


def parse(spec) -> AnswerMap:
    """``prior.answers`` as an :class:`AnswerMap`; a clear error naming the maps otherwise."""
    text = "soft" if spec is None else str(spec).strip()
    name, _, raw = text.partition(":")
    if name not in MAPS:
        raise BadAnswerMap(f"prior.answers={text!r}: no such answer map; the maps are "
                           f"{', '.join(sorted(MAPS))} (NAME or NAME:PARAM, e.g. topk:3)")
    fn, default, valid, what = MAPS[name]
    if default is None:
        if raw:
            raise BadAnswerMap(f"prior.answers={text!r}: {name} takes no parameter (write {name})")
        return AnswerMap(name, None)
    try:
        param = float(raw) if raw else float(default)
    except ValueError:
        raise BadAnswerMap(f"prior.answers={text!r}: the parameter of {name} must be {what}, got {raw!r}") from None
    if not valid(param):
        raise BadAnswerMap(f"prior.answers={text!r}: the parameter of {name} must be {what}, got {raw!r}")
    return AnswerMap(name, param)
