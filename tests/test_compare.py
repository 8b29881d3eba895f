"""rliable's statistics as llmhrl reports them, and the comparison page of a real sweep over
learner.discount (`llmhrl results --by`)."""

import json
import re

import numpy as np
import pytest

from llmhrl.analysis import stats
from tests.conftest import TINY, run_cli


def test_iqm_is_the_mean_of_the_middle_half_with_a_ci_around_it():
    e = stats.iqm([0, 1, 2, 3, 4, 5, 6, 7], reps=2000)
    assert e.value == pytest.approx(3.5)  # the mean of 2, 3, 4, 5
    assert e.low <= e.value <= e.high and e.high - e.low > 0.5
    # a constant has a zero-width interval
    c = stats.iqm([0.9] * 5, reps=500)
    assert (c.value, c.low, c.high) == pytest.approx((0.9, 0.9, 0.9))


def test_the_bootstrap_is_seeded_and_leaves_numpy_as_it_was():
    np.random.seed(7)
    before = np.random.get_state()[1].copy()
    a = stats.iqm([0.1, 0.5, 0.7, 0.9, 1.0], reps=1000)
    assert np.array_equal(np.random.get_state()[1], before)
    assert stats.iqm([0.1, 0.5, 0.7, 0.9, 1.0], reps=1000) == a
    assert stats.iqm([0.1, 0.5, 0.7, 0.9, 1.0], reps=1000, seed=1) != a


def test_probability_of_improvement():
    assert stats.probability_of_improvement([5, 6, 7], [1, 2, 3], reps=500).value == 1.0
    assert stats.probability_of_improvement([1, 2, 3], [5, 6, 7], reps=500).value == 0.0
    assert stats.probability_of_improvement([1, 2, 3], [1, 2, 3], reps=500).value == 0.5
    # 2 of the 4 pairs won, 1 tied: (2 + 0.5) / 4
    p = stats.probability_of_improvement([1, 3], [1, 2], reps=500)
    assert p.value == pytest.approx(0.625) and 0.0 <= p.low <= p.value <= p.high <= 1.0
    with pytest.raises(ValueError, match="finite"):
        stats.iqm([1.0, float("nan")])


def test_a_sweep_over_the_discount_makes_its_comparison_page(tmp_path):
    sweep = tmp_path / "multirun" / "discount"
    r = run_cli("train", "-m", "method=vanilla,llmxhrl", "prior=simulated", "learner.discount=smdp,decision",
                "seed=0,1", *TINY, "eval.episodes=4", f"hydra.sweep.dir={sweep}",
                "hydra.sweep.subdir=${method.name}_${learner.discount}_seed${seed}")
    assert r.returncode == 0, r.stderr[-2000:]
    out = tmp_path / "docs"
    r = run_cli("results", str(sweep), "--by", "learner.discount", "--out", str(out))
    assert r.returncode == 0, r.stderr[-2000:]
    page = (out / "discount.md").read_text()
    assert f"llmhrl results {sweep} --by learner.discount --out {out}" in page
    # every run, with the final success of its eval.json
    for d in sorted(sweep.glob("*_seed*")):
        ev = json.loads((d / "eval.json").read_text())
        method, discount, seed = re.match(r"(\w+?)_(smdp|decision)_seed(\d)", d.name).groups()
        prior = "none" if method == "vanilla" else "simulated0.1"
        row = f"| unlock_reach | ppo | {method} | {prior} | {discount} | {seed} | {ev['success_rate']:.2f} |"
        assert row in page, row
    # each method and prior under each discount, and the two compared
    for method, prior in (("vanilla", "none"), ("llmxhrl", "simulated0.1")):
        for discount in ("smdp", "decision"):
            assert f"| ppo | {method} | {prior} | {discount} | 2 |" in page
        assert f"| ppo | {method} | {prior} | a=decision, b=smdp |" in page
    assert "| ppo | llmxhrl | simulated0.1 | " in page.split("The prior's effect")[1]


def test_a_comparison_by_a_setting_the_runs_lack_names_it(tmp_path):
    sweep = tmp_path / "s"
    r = run_cli("train", "-m", "method=vanilla", "seed=0", *TINY, "eval.episodes=2", f"hydra.sweep.dir={sweep}")
    assert r.returncode == 0, r.stderr[-2000:]
    r = run_cli("results", str(sweep), "--by", "learner.no_such_key", "--out", str(tmp_path / "o"))
    assert r.returncode != 0
    assert "has no setting learner.no_such_key" in r.stderr and "Traceback" not in r.stderr


def test_the_bootstrap_computes_what_rliable_computes():
    from rliable import metrics

    rng = np.random.default_rng(0)
    for shape in ((5, 1), (3, 2), (20, 1), (7, 3)):
        x = rng.integers(0, 4, shape) / 3.0  # ties, as success rates have
        y = rng.uniform(size=(shape[0] + 1, shape[1]))
        assert stats.iqm_of(x)[0] == pytest.approx(metrics.aggregate_iqm(x))
        assert stats.improvement_of(x, y)[0] == pytest.approx(metrics.probability_of_improvement(x, y))
        assert stats.improvement_of(x, x)[0] == pytest.approx(metrics.probability_of_improvement(x, x))


def test_the_sample_efficiency_curve_is_rliables_iqm_per_frame_with_a_band():
    from rliable import metrics

    rng = np.random.default_rng(3)
    curves = rng.random((5, 30))
    curves[:, :3] = np.nan  # before the first runs logged enough episodes
    curves[1, 3] = np.nan
    point, lo, hi = stats.iqm_curve(curves, reps=300)
    for f in range(5, 30):
        assert point[f] == pytest.approx(metrics.aggregate_iqm(curves[:, f:f + 1]))
    assert np.isnan(point[:4]).all() and np.isnan(lo[:4]).all()
    assert (lo[4:] <= point[4:] + 1e-12).all() and (point[4:] <= hi[4:] + 1e-12).all() and (hi[4:] - lo[4:]).max() > 0
    assert np.array_equal(stats.iqm_curve(curves, reps=300)[1], lo, equal_nan=True)  # seeded
    one = stats.iqm_curve(curves[:1], reps=300)
    assert np.array_equal(one[0], one[1], equal_nan=True)
