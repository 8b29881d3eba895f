"""The documentation site builds (``mkdocs build --strict``: a broken link fails), its references
are generated from the code, and a results page generated from runs says what their eval.json says."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from tests.conftest import TINY, run_cli

ROOT = Path(__file__).resolve().parents[1]


def _nav_files(nav) -> list[str]:
    out = []
    for entry in nav:
        for v in (entry.values() if isinstance(entry, dict) else [entry]):
            out += _nav_files(v) if isinstance(v, list) else [v]
    return out


def test_mkdocs_build_strict(tmp_path):
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    r = subprocess.run([str(Path(sys.executable).parent / "mkdocs"), "build", "--strict", "-d", str(tmp_path)],
                       cwd=ROOT, capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    cli = (tmp_path / "reference" / "cli" / "index.html").read_text()
    for command in ("llmhrl train", "llmhrl prior inspect", "llmhrl skills pretrain", "llmhrl results"):
        assert command in cli, command
    config = (tmp_path / "reference" / "config" / "index.html").read_text()
    for field in ("checkpoint_interval_s", "error_rate", "minibatch_size"):  # conf/ files' fields
        assert field in config, field
    assert "{{" not in cli + config  # every marker was replaced


def test_every_page_is_in_the_nav():
    cfg = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    nav = set(_nav_files(cfg["nav"]))
    pages = {p.relative_to(ROOT / "docs").as_posix() for p in (ROOT / "docs").rglob("*.md")
             if not p.relative_to(ROOT / "docs").as_posix().startswith("results/")}
    assert pages - nav == set()
    assert {p for p in nav if not (ROOT / "docs" / p).exists()} == set()


def test_readme_is_short_and_its_links_exist():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 150  # a front page: the rest is in docs/
    # the code version is in the generated table's caption, not in the prose
    assert len(re.findall(r"`[0-9a-f]{7,40}`", text)) <= 1
    links = re.findall(r"\]\((docs/[^)#]+)", text)
    assert links and [link for link in links if not (ROOT / link).exists()] == []


def test_results_page_numbers_are_the_runs_eval_json(tmp_path):
    from llmhrl.analysis.figures import DuplicateRuns
    from llmhrl.analysis.results import results_page

    sweep = tmp_path / "sweep"
    r = run_cli("train", "-m", "task=unlock_reach", "method=vanilla,oracle", "seed=0,1", *TINY,
                "hydra.launcher.n_jobs=1", "train.torch_threads=1", f"hydra.sweep.dir={sweep}")  # in-process
    assert r.returncode == 0, r.stderr[-3000:]
    page = results_page(sweep, tmp_path / "docs", command="llmhrl results sweep")
    text = page.read_text()
    assert "llmhrl results sweep" in text and "code version" in text
    assert "before runs recorded it" not in text  # said only where a run lacks its code version
    rows = {}
    for line in text.split("## Every run", 1)[1].splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 9 and cells[0] == "unlock_reach":
            rows[cells[8].strip("`")] = cells
    evals = {p.parent.name: json.loads(p.read_text()) for p in sweep.rglob("eval.json")}
    assert len(evals) == 4 and set(rows) == set(evals)
    for run, ev in evals.items():
        task, method, prior, seed, success = rows[run][:5]
        assert (task, method, int(seed)) == (ev["task"], ev["method"], ev["seed"])
        assert float(success) == round(ev["success_rate"], 2)
        assert ev["code_version"]  # every run records the code that trained it
    assert list((tmp_path / "docs" / "sweep").rglob("*.png"))  # the figure beside the page
    assert "](sweep/" in text  # and the page shows it
    assert "Not finished" not in text and "more not finished" not in text

    # a run still training (no eval.json) is in no table, and the page and the command say so
    import shutil

    partial = tmp_path / "partial"
    shutil.copytree(sweep, partial)
    stopped = next(partial.glob("*vanilla*seed1"))
    (stopped / "eval.json").unlink()
    steps = json.loads((stopped / "metrics.jsonl").read_text().splitlines()[-1])["env_steps"]
    text = results_page(partial, tmp_path / "docs", command="c").read_text()
    assert "from 3 runs in" in text and "(1 more not finished, in no table or figure" in text
    done, left = text.split("## Not finished", 1)
    assert f"`{stopped.name}`" not in done and f"`{stopped.name}`" in left
    assert f"not evaluated ({steps:,} of 1,500 steps; stopped, last iteration " in left  # TINY's budget
    r = run_cli("results", str(partial), "--no-accuracy", "--out", str(tmp_path / "docs"))
    assert r.returncode == 0, r.stderr[-3000:]
    assert "left out: 1 run(s) not finished" in r.stderr and stopped.name in r.stderr, r.stderr
    # while a process holds the run's lock (train holds it as it works there), it is training now
    import fcntl

    from llmhrl.analysis.summary import progress, summarize

    with (stopped / ".lock").open("a") as held:
        fcntl.flock(held, fcntl.LOCK_EX)
        r = run_cli("summary", str(partial))
    assert f"not evaluated ({steps:,} of 1,500 steps; training now, last iteration " in r.stdout, r.stdout
    assert "; stopped" in progress(summarize(stopped))  # the lock released

    # one page over several directories (here a copy of one run as seed 7), and a task filter
    other = tmp_path / "other" / "vanilla_seed7"
    shutil.copytree(next(sweep.glob("*vanilla*seed1")), other)
    ev = json.loads((other / "eval.json").read_text())
    (other / "eval.json").write_text(json.dumps({**ev, "seed": 7}))
    both = results_page([sweep, tmp_path / "other"], tmp_path / "docs", command="c", name="both").read_text()
    assert "from 5 runs in" in both and "`other/vanilla_seed7`" in both
    from llmhrl.analysis.compare import NoRuns

    with pytest.raises(NoRuns, match="no finished run"):
        results_page([sweep, tmp_path / "other"], tmp_path / "docs", command="c", name="x", tasks=["battle"])
    # the same run in two directories: which one counts is for the user to say
    shutil.copytree(next(sweep.glob("*vanilla*seed1")), tmp_path / "other" / "again")
    with pytest.raises(DuplicateRuns, match="two runs of unlock_reach vanilla"):
        results_page([sweep, tmp_path / "other"], tmp_path / "docs", command="c", name="both")
    # and on the command line it is the message (a UserError), not a traceback
    r = run_cli("results", str(sweep), str(tmp_path / "other"), "--page", "both", "--no-accuracy",
                "--out", str(tmp_path / "docs"))
    assert r.returncode == 2 and r.stderr.startswith("Error: two runs of unlock_reach vanilla"), r.stderr


def test_getting_started_lists_every_config_group_option():
    """The config-group table of docs/getting-started.md names every file of conf/<group>/ (a
    provider added to conf/prior/ must appear there too)."""
    rows = {}
    for line in (ROOT / "docs" / "getting-started.md").read_text().splitlines():
        m = re.match(r"\| `([\w/]+)` \| (.*?) \|", line)
        if m:
            rows[m.group(1)] = set(re.findall(r"`([\w.-]+)`", m.group(2)))
    for group in ("env", "task", "method", "prior", "experiment", "skills", "learner", "logger"):
        options = {p.stem for p in (ROOT / "conf" / group).glob("*.yaml") if not p.stem.startswith("_")}
        assert options <= rows[group] | {"none"}, (group, sorted(options - rows[group]))


def test_make_clean_keeps_the_runs(tmp_path):
    """`make clean` removes what the tools regenerate, in the checkout, never runs/ or multirun/
    (it once ran `rm -rf runs multirun` in whatever directory it was called from); the runs go
    only with `make clean-runs CONFIRM=yes`."""
    make = ["make", "-f", str(ROOT / "Makefile")]
    dry = subprocess.run([*make, "-n", "clean"], capture_output=True, text=True, cwd=tmp_path)
    assert dry.returncode == 0 and f"{ROOT}/site" in dry.stdout, dry.stdout
    removed = [Path(w).name for w in dry.stdout.split() if w not in ("rm", "-rf")]
    assert "runs" not in removed and "multirun" not in removed, dry.stdout
    (tmp_path / "runs").mkdir()
    refused = subprocess.run([*make, "clean-runs", f"ROOT={tmp_path}/"], capture_output=True, text=True,
                             cwd=tmp_path)
    assert refused.returncode != 0 and "make clean-runs CONFIRM=yes" in refused.stdout + refused.stderr
    assert (tmp_path / "runs").is_dir()
    done = subprocess.run([*make, "clean-runs", f"ROOT={tmp_path}/", "CONFIRM=yes"], capture_output=True,
                          text=True, cwd=tmp_path)
    assert done.returncode == 0 and not (tmp_path / "runs").exists(), done.stderr


def test_reference_pages_are_short():
    """Reference pages, not logs: the history of measurements is in CHANGELOG.md."""
    long = {p.relative_to(ROOT).as_posix(): n for p in (ROOT / "docs").rglob("*.md")
            if not p.relative_to(ROOT / "docs").as_posix().startswith("results/")
            and (n := len(p.read_text().splitlines())) > 250}
    assert long == {}
