"""Statistics across seeds, with rliable (Agarwal et al. 2021): the interquartile mean with a
stratified bootstrap confidence interval, and the probability of improvement (Mann-Whitney's
P(X > Y), ties counting one half) with its own bootstrap interval.

rliable draws its bootstrap indices from numpy's global generator; every function here seeds it
(and puts the caller's state back), so a page made twice from the same runs says the same.

The point estimates are rliable's own functions. Within its bootstrap the same quantities are
computed by the numpy functions below (a test holds them equal to rliable's on random scores):
rliable's ``aggregate_iqm`` (scipy's ``trim_mean``) and ``probability_of_improvement`` (scipy's
Mann-Whitney U) cost 0.9 and 3.6 ms per resample here, and a page of a few hundred runs took ten
minutes.
"""

from __future__ import annotations

import contextlib
import logging
from dataclasses import dataclass

import numpy as np

REPS = 2_000  # bootstrap replications of every interval
CONFIDENCE = 0.95


@dataclass(frozen=True)
class Estimate:
    """A point estimate and its confidence interval."""

    value: float
    low: float
    high: float

    def text(self, fmt: str = "{:.2f}") -> str:
        return f"{fmt.format(self.value)} [{fmt.format(self.low)}, {fmt.format(self.high)}]"


@contextlib.contextmanager
def _seeded(seed: int):
    state = np.random.get_state()
    np.random.seed(seed)
    # rliable logs an INFO line per estimate
    logger = logging.getLogger("absl")
    level = logger.level
    logger.setLevel(logging.WARNING)
    try:
        yield
    finally:
        np.random.set_state(state)
        logger.setLevel(level)


def _matrix(x) -> np.ndarray:
    """Runs x tasks: a 1-D array of per-seed scores is one task."""
    a = np.asarray(x, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[0] == 0:
        raise ValueError(f"scores must be runs x tasks with at least one run, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError("scores must be finite (give a run that never got there its censoring value)")
    return a


def interquartile_mean(x) -> float:
    """Interquartile mean: the mean of the middle 50% of the values (every value of a matrix),
    rliable's ``aggregate_iqm``."""
    x = np.sort(np.asarray(x, dtype=float), axis=None)
    n = len(x)
    lo, hi = int(np.floor(0.25 * n)), int(np.ceil(0.75 * n))
    return float(x[lo:hi].mean()) if hi > lo else float(x.mean())


def iqm_of(scores: np.ndarray) -> np.ndarray:
    """:func:`interquartile_mean` as a 1-array (what rliable's bootstrap calls)."""
    return np.array([interquartile_mean(scores)])


def improvement_of(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """rliable's ``probability_of_improvement``: per task the share of (x, y) run pairs with x > y,
    ties counting one half, averaged over tasks; as a 1-array."""
    per_task = [float((xt[:, None] > yt[None, :]).mean() + 0.5 * (xt[:, None] == yt[None, :]).mean())
                for xt, yt in zip(np.asarray(x, float).T, np.asarray(y, float).T)]
    return np.array([np.mean(per_task)])


def iqm(scores, reps: int = REPS, seed: int = 0) -> Estimate:
    """Interquartile mean over all runs and tasks of ``scores`` (runs x tasks, or one task's
    per-seed values) with its stratified bootstrap CI (runs resampled within each task)."""
    from rliable import library, metrics

    a = _matrix(scores)
    with _seeded(seed):
        _, ci = library.get_interval_estimates({"x": a}, iqm_of, reps=reps, confidence_interval_size=CONFIDENCE)
    return Estimate(float(metrics.aggregate_iqm(a)), float(ci["x"][0, 0]), float(ci["x"][1, 0]))


def probability_of_improvement(x, y, reps: int = REPS, seed: int = 0) -> Estimate:
    """P(X > Y): the probability that a run of X scores higher than a run of Y on the same task,
    averaged over tasks, with its stratified bootstrap CI (X's and Y's runs resampled
    independently within each task). Higher scores are better: pass minus a cost."""
    from rliable import library, metrics

    a, b = _matrix(x), _matrix(y)
    if a.shape[1] != b.shape[1]:
        raise ValueError(f"X and Y must have the same tasks, got {a.shape[1]} and {b.shape[1]}")
    with _seeded(seed):
        _, ci = library.get_interval_estimates({"x": [a, b]}, improvement_of, reps=reps,
                                               confidence_interval_size=CONFIDENCE)
    return Estimate(float(metrics.probability_of_improvement(a, b)), float(ci["x"][0, 0]), float(ci["x"][1, 0]))


def iqm_of_frames(scores: np.ndarray) -> np.ndarray:
    """The IQM over runs at every frame of ``scores`` (runs x tasks x frames): what rliable's
    sample-efficiency curves compute (``aggregate_iqm`` per frame), vectorized; NaN at a frame
    where a run has no value yet."""
    a = np.asarray(scores, dtype=float)
    flat = a.reshape(-1, a.shape[-1])
    n = flat.shape[0]
    lo, hi = int(np.floor(0.25 * n)), int(np.ceil(0.75 * n))
    srt = np.sort(flat, axis=0)
    out = srt[lo:hi].mean(0) if hi > lo else srt.mean(0)
    return np.where(np.isnan(flat).any(0), np.nan, out)


def iqm_curve(curves, reps: int = 500, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A sample-efficiency curve as rliable draws one: the IQM over seeds (rows of ``curves``, one
    task; or runs x tasks x frames) at every frame, with its stratified bootstrap 95% band."""
    from rliable import library

    a = np.asarray(curves, dtype=float)
    if a.ndim == 2:
        a = a[:, None, :]
    point = iqm_of_frames(a)
    if a.shape[0] < 2:
        return point, point, point
    with _seeded(seed):
        # rliable's bootstrap needs finite scores: a frame before a run's first value is NaN after
        _, ci = library.get_interval_estimates({"x": np.nan_to_num(a, nan=-1.0)}, iqm_of_frames, reps=reps,
                                               confidence_interval_size=CONFIDENCE)
    lo, hi = ci["x"][0], ci["x"][1]
    missing = np.isnan(point)
    return point, np.where(missing, np.nan, lo), np.where(missing, np.nan, hi)
