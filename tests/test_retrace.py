"""`llmhrl retrace`: a run trained again at another code version, compared row for row, and the
record of an identical retrace that a results page names beside the older version."""

import json
import shutil

import pytest

from llmhrl.analysis.retrace import RetraceError, compare, record, retraced
from llmhrl.analysis.versus import BEGIN, END, versus_page
from tests.conftest import run_cli
from tests.test_versus import fake_run, make_sweep


def _again(run, dest, version="new5678", **changed):
    """``run`` trained again at ``version``: other timings and answer sources, ``changed`` in its last row."""
    shutil.copytree(run, dest)
    rows = [json.loads(x) for x in (dest / "metrics.jsonl").read_text().splitlines()]
    for r in rows:
        r.update(steps_per_s=123.0, prior_live_calls=7, prior_cache_hits=2)
    rows[-1].update(changed)
    (dest / "metrics.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    ev = json.loads((dest / "eval.json").read_text())
    ev.update(code_version=version, train_wall_s=99.0)
    (dest / "eval.json").write_text(json.dumps(ev))
    return dest


def test_an_identical_retrace_is_recorded_and_named_on_the_page(tmp_path):
    sweep = tmp_path / "sweep"
    make_sweep(sweep)
    old = sweep / "unlock_reach_llmxhrl_smollm_seed0"
    new = _again(old, tmp_path / "new" / "unlock_reach_llmxhrl_smollm_seed0")
    result = compare(new, old)
    assert result.identical, result.text()
    assert "identical: 10 metrics rows" in result.text()
    # one run of the sweep at the new version: the page names both versions and the retrace
    one = sweep / "key_corridor_v0_vanilla_none_seed0" / "eval.json"
    one.write_text(json.dumps({**json.loads(one.read_text()), "code_version": "new5678"}))
    record(sweep, new, old, result)
    assert retraced(sweep) == {"abc1234": {"by": "new5678", "runs": [
        ["sweep/unlock_reach_llmxhrl_smollm_seed0", "new/unlock_reach_llmxhrl_smollm_seed0"]]}}
    readme = tmp_path / "README.md"
    readme.write_text(f"{BEGIN}\n{END}\n")
    page = versus_page(sweep, tmp_path / "out", "vanilla", command="CMD", readme=readme, reps=100,
                       figures=False).read_text()
    assert "`new5678` (1 runs) and `abc1234` (15 runs), whose training code `new5678` retraced" in page
    assert "`new/unlock_reach_llmxhrl_smollm_seed0` against `sweep/unlock_reach_llmxhrl_smollm_seed0`, listed in" in page
    caption = readme.read_text()
    assert "at code version `new5678` (15 of them of an older version that it retraced" in caption
    assert "abc1234" not in caption


def test_a_retrace_that_differs_names_the_first_difference_and_is_not_recorded(tmp_path):
    old = fake_run(tmp_path / "a", "unlock_reach", "vanilla", "minilm", 0, 0.8, 50_000)
    new = _again(old, tmp_path / "b" / old.name, train_success=0.5)
    result = compare(new, old)
    assert not result.identical
    assert "1 rows differ, the first at row 10: train_success 0.5 against 1.0" in result.text()
    with pytest.raises(RetraceError, match="does not retrace"):
        record(tmp_path / "a", new, old, result)
    assert not (tmp_path / "a" / "retraced.json").exists()
    r = run_cli("retrace", str(new), str(old), "--record", str(tmp_path / "a"))
    assert r.returncode == 2 and "does not retrace" in r.stderr
    r = run_cli("retrace", str(new), str(old))
    assert r.returncode == 1 and "different: 1 rows differ" in r.stdout


def test_bad_input_is_named(tmp_path):
    old = fake_run(tmp_path / "a", "unlock_reach", "vanilla", "minilm", 0, 0.8, 50_000)
    same = _again(old, tmp_path / "b" / old.name, version="abc1234")
    with pytest.raises(RetraceError, match="both of code version abc1234"):
        record(tmp_path / "a", same, old, compare(same, old))
    (tmp_path / "empty").mkdir()
    with pytest.raises(RetraceError, match="holds no finished run"):
        compare(tmp_path / "empty", old)
    (tmp_path / "a" / "retraced.json").write_text("{not json")
    with pytest.raises(RetraceError, match="is no JSON"):
        retraced(tmp_path / "a")
