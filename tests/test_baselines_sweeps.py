"""Baselines (shaped, oracle, saycan), experiment presets, launchers, figures and tables."""

import json
import os
from pathlib import Path

import numpy as np
import pytest

from llmhrl.analysis.figures import iqm, make_figures
from llmhrl.envs import make_task
from llmhrl.envs.shaping import SubtaskShaping
from llmhrl.runner import build
from llmhrl.runner.train import train
from tests.conftest import TINY, make_cfg, run_cli

@pytest.mark.parametrize("method", ["llmxhrl", "vanilla", "shaped", "oracle", "saycan"])
def test_every_method_runs_end_to_end(method, tiny_cfg, tmp_path):
    result = train(tiny_cfg(f"method={method}", "prior=simulated", "prior.error_rate=0.0",
                            "eval.episodes=10"), tmp_path)
    assert (tmp_path / "eval.json").exists() and result["method"] == method
    if method == "oracle":
        assert result["success_rate"] == 1.0 and result["prior_queries"] == 0
    if method == "saycan":  # follows an exact prior, and needs it at deployment
        assert result["success_rate"] == 1.0 and result["prior_queries"] > 0
        # and eval.json says how the prior answered (its own memory, the model, the caches)
        assert result["prior_queries"] == result["prior_memo_hits"] + result["prior_calls"]
        assert result["prior_calls"] == (result["prior_live_calls"] + result["prior_cache_hits"]
                                         + result["prior_shipped_hits"])
    learns = method in ("llmxhrl", "vanilla", "shaped")
    assert (tmp_path / "metrics.jsonl").exists() == learns


def test_evaluation_names_the_skills_the_agent_chose():
    from llmhrl.runner.evaluate import oracle_policy, run_episodes

    env = build.option_env(make_cfg(*TINY))
    result = run_episodes(env, oracle_policy, 1, seed=0)
    n = int(result["mean_decisions"])  # the oracle runs each sub-task of the plan once
    assert n >= 3 and len(result["skills_chosen"]) == min(n, 5)
    assert set(result["skills_chosen"].values()) == {round(1 / n, 3)}


@pytest.mark.parametrize("task", ["unlock_reach", "key_corridor_v0", "key_corridor_v1"])
def test_oracle_solves_every_task_and_shaping_pays_each_subtask_once(task):
    cfg = make_cfg(f"task={task}", "method=shaped", "learner.gamma=1.0")  # undiscounted sums
    env = build.option_env(cfg)
    n_stages = {"unlock_reach": 2, "key_corridor_v0": 2, "key_corridor_v1": 3}[task]
    for seed in range(10):
        env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            _, r, term, trunc, info = env.step(env.library.index[env.unwrapped.oracle_subtask()])
            total += r
            done = term or trunc
        assert info["success"] and env.unwrapped.subtasks_done() == n_stages
        # success pays 1, and each sub-task of the plan pays the bonus exactly once
        assert total == pytest.approx(1.0 + 0.1 * n_stages)
    # by hand, with gamma = 1: picking the key pays the bonus, dropping and re-picking it does not
    from llmhrl.skills.minigrid import minigrid_skills
    from llmhrl.skills.option_env import OptionEnv

    oenv = OptionEnv(SubtaskShaping(make_task("unlock_reach"), reward=0.5), minigrid_skills(), gamma=1.0)
    oenv.reset(seed=0)
    color = oenv.unwrapped.door.color
    rewards = [oenv.step(oenv.library.index[d])[1] for d in (f"pick:{color}:key", "drop", f"pick:{color}:key")]
    assert rewards == [0.5, 0.0, 0.0]
    assert oenv.step(oenv.library.index[f"unlock:{color}:door"])[1] == 0.5


def test_v1_oracle_reads_avoided_doors_from_the_goal():
    env = make_task("key_corridor_v1")
    for seed in range(20):
        env.reset(seed=seed)
        u = env.unwrapped
        avoid = u.avoided_colors()
        assert len(avoid) == 2 and all(c in u.goal_text for c in avoid)
        first = u.oracle_subtask()
        assert first.startswith("open:") and first.split(":")[1] not in avoid


# Every experiment preset runs (tiny) in tests/test_readme.py, through the documented command
# that uses it (test_every_preset_is_run_by_a_documented_command there).


def test_finished_sweep_is_skipped_when_rerun(tmp_path):
    args = ["train", "-m", "experiment=fig_minigrid_fast", *TINY, "train.env_steps=200",
            "eval.episodes=2", "seed=0", "task=unlock_reach", "method=vanilla,oracle",
            f"hydra.sweep.dir={tmp_path}"]
    assert run_cli(*args).returncode == 0
    stamps = {p: p.stat().st_mtime_ns for p in tmp_path.rglob("eval.json")}
    assert len(stamps) == 2
    assert run_cli(*args).returncode == 0
    assert {p: p.stat().st_mtime_ns for p in tmp_path.rglob("eval.json")} == stamps
    # each job's train.log (Hydra's job log) has the run's lines, its progress and the skip
    logs = {p.parent.name: p.read_text() for p in tmp_path.rglob("train.log")}
    assert len(logs) == 2
    vanilla = next(v for k, v in logs.items() if "vanilla" in k)
    for mark in ("unlock_reach/vanilla/none/s0: prior none", "started afresh", "[llmhrl.run.progress]",
                 "200/200 steps (100%)", "evaluation: success", "finished before", "skipped"):
        assert mark in vanilla, (mark, vanilla)
    oracle = next(v for k, v in logs.items() if "oracle" in k)
    assert "does not learn" in oracle and "evaluation: success 1.00" in oracle


# The Ray launcher on a local Ray: tests/test_readme.py runs the README's cluster command that way.


def _synthetic_run(root, task, method, seed, success, curve=None, prior="minilm(all-MiniLM-L6-v2)",
                   skills="planner", lm=False):
    uses_prior = method in ("llmxhrl", "saycan")
    d = root / f"{task}_{method}_{skills}_{prior.split('(')[0] if uses_prior else 'none'}_seed{seed}"
    d.mkdir(parents=True)
    (d / "eval.json").write_text(json.dumps({
        "task": task, "method": method, "seed": seed, "success_rate": success,
        "train_prior": prior if uses_prior else None, "train_prior_is_language_model": lm and uses_prior}))
    (d / "config.yaml").write_text(f"prior:\n  name: minilm\ntrain:\n  env_steps: 1000\nskills:\n  name: {skills}\n")
    if curve is not None:
        rows = [{"env_steps": 100 * (i + 1), "train_success": s, "prior": prior if uses_prior else None}
                for i, s in enumerate(curve)]
        (d / "metrics.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))


def test_plot_draws_figures_and_tables_from_a_synthetic_sweep(tmp_path):
    sweep = tmp_path / "sweep"
    for seed, final in enumerate([0.2, 0.9, 1.0, 1.0]):
        # llmxhrl: success 1.0 from the 3rd iteration on (3-iteration average reaches 0.9 at 500)
        _synthetic_run(sweep, "unlock_reach", "llmxhrl", seed, final, [0.0, 0.5, 1.0, 1.0, 1.0, 1.0])
        _synthetic_run(sweep, "unlock_reach", "vanilla", seed, 0.1, [0.0] * 6)
    _synthetic_run(sweep, "unlock_reach", "oracle", 0, 1.0)
    _synthetic_run(sweep, "unlock_reach", "saycan", 0, 0.3)
    out = tmp_path / "fig"
    written = make_figures(sweep, out, lambda task, runs: {"top1_accuracy": 0.5, "yes_precision": 0.4,
                                                             "yes_recall": 0.6})
    assert (out / "unlock_reach.png").stat().st_size > 1000 and (out / "unlock_reach.pdf").exists()
    table = (out / "unlock_reach.md").read_text()
    assert "minilm(all-MiniLM-L6-v2)" in table and "top-1 accuracy 0.50" in table
    row = next(line for line in table.splitlines() if line.startswith("| LLMxHRL"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[1] == "4" and cells[2] == f"{np.mean([0.2, 0.9, 1.0, 1.0]):.2f}"
    assert cells[3].startswith(f"{iqm([0.2, 0.9, 1.0, 1.0]):.2f}")  # IQM of 0.2,0.9,1,1 = 0.95
    assert cells[4] == "300"  # the 3-iteration average (0, .5, 1) reaches 0.5 at step 300
    assert cells[5] == "500"  # ... and 0.9 at step 500
    van = next(line for line in table.splitlines() if line.startswith("| Vanilla"))
    assert van.rstrip().endswith("never | never |")
    assert any("Oracle" in line and "1.00" in line for line in table.splitlines())
    assert len(written) == 3
    assert iqm([0.2, 0.9, 1.0, 1.0]) == pytest.approx(0.95)


def test_prior_accuracy_plot_places_each_prior_at_its_measured_information(tmp_path):
    sweep = tmp_path / "sweep"
    priors = {"smollm(SmolLM2-135M-Instruct.Q4_1)": (0.25, [0.3, 0.5], True, 0.1),
              "minilm(all-MiniLM-L6-v2)": (0.5, [0.9, 1.0], False, 0.62)}
    for prior, (_, finals, lm, _) in priors.items():
        for seed, final in enumerate(finals):
            _synthetic_run(sweep, "unlock_reach", "llmxhrl", seed, final, [0.0, 1.0], prior=prior, lm=lm)
    _synthetic_run(sweep, "unlock_reach", "vanilla", 0, 0.2, [0.0, 0.0])
    asked = []

    def top1(task, runs):
        named = {r["prior"] for r in runs if r["prior"]}
        assert len(named) == 1  # one prior's runs at a time (with the runs that use none)
        asked.append(named.pop())
        return {"top1_accuracy": priors[asked[-1]][0], "yes_precision": 0.5, "yes_recall": 0.5,
                "information_gain_nats": priors[asked[-1]][3], "recall_at_3": 0.7}

    written = make_figures(sweep, tmp_path / "fig", top1)
    md = (tmp_path / "fig" / "prior_accuracy.md").read_text()
    assert ("| unlock_reach | 1000 steps | LLMxHRL (ours) | smollm(SmolLM2-135M-Instruct.Q4_1) | yes | 0.10 | "
            "0.70 | 0.25 | 2 | 0.40 |") in md
    assert "| minilm(all-MiniLM-L6-v2) | no | 0.62 | 0.70 | 0.50 | 2 | 0.95 |" in md
    assert "| Vanilla HRL | (none) | - | - | - | - | 1 | 0.20 |" in md
    assert (tmp_path / "fig" / "prior_accuracy.png").stat().st_size > 1000
    assert sorted(set(asked)) == sorted(priors) and tmp_path / "fig" / "prior_accuracy.png" in written
    assert (tmp_path / "fig" / "unlock_reach_priors.png").stat().st_size > 1000  # every prior's curve


def test_prior_accuracy_plot_counts_learned_skill_runs(tmp_path):
    """A sweep on the learned skills under several priors (experiment=learned_crafter) gets its
    accuracy rows and every prior's curve: the runs' method label carries the library."""
    sweep = tmp_path / "sweep"
    for prior, finals in {"minilm(all-MiniLM-L6-v2)": [0.9, 0.8], "simulated(error_rate=0.1)": [1.0, 0.9]}.items():
        for seed, final in enumerate(finals):
            _synthetic_run(sweep, "make_stone_pickaxe", "llmxhrl", seed, final, [0.0, 1.0], prior=prior,
                           skills="learned")
    _synthetic_run(sweep, "make_stone_pickaxe", "vanilla", 0, 0.5, [0.0, 0.5], skills="learned")
    make_figures(sweep, tmp_path / "fig", lambda task, runs: {"top1_accuracy": 0.3, "yes_precision": 0.3,
                                                             "yes_recall": 0.3})
    md = (tmp_path / "fig" / "prior_accuracy.md").read_text()
    assert "| LLMxHRL (ours) + learned skills | minilm(all-MiniLM-L6-v2) | no | - | - | 0.30 | 2 | 0.85 |" in md
    assert "| LLMxHRL (ours) + learned skills | simulated(error_rate=0.1) | no | - | - | 0.30 | 2 | 0.95 |" in md
    assert "| Vanilla HRL + learned skills | (none) | - | - | - | - | 1 | 0.50 |" in md


def test_plot_shows_learned_skill_runs_as_their_own_line(tmp_path):
    sweep = tmp_path / "sweep"
    for seed in range(2):
        _synthetic_run(sweep, "key_corridor_v0", "llmxhrl", seed, 1.0, [0.0, 1.0, 1.0, 1.0])
        _synthetic_run(sweep, "key_corridor_v0", "llmxhrl", seed, 0.5, [0.0, 0.0, 0.5, 0.5], skills="learned")
    make_figures(sweep, tmp_path / "fig")
    table = (tmp_path / "fig" / "key_corridor_v0.md").read_text().splitlines()
    planner = next(line for line in table if line.startswith("| LLMxHRL (ours) |"))
    learned = next(line for line in table if line.startswith("| LLMxHRL (ours) + learned skills |"))
    assert "| 2 | 1.00 |" in planner and "| 2 | 0.50 |" in learned


def test_plot_cli_and_prior_quality_plot(tmp_path):
    sweep = tmp_path / "pq"
    for i, err in enumerate([0.0, 0.2]):
        for m, s in (("llmxhrl", 1.0 - err), ("saycan", 0.9 - err)):
            d = sweep / f"{m}_{err}"
            d.mkdir(parents=True)
            (d / "eval.json").write_text(json.dumps({"task": "unlock_reach", "method": m, "seed": 0,
                                                     "success_rate": s,
                                                     "train_prior": f"simulated(error_rate={err})"}))
            (d / "config.yaml").write_text(f"prior:\n  name: simulated\n  error_rate: {err}\n")
            if m == "llmxhrl":
                (d / "metrics.jsonl").write_text("".join(json.dumps({"env_steps": 100 * (k + 1),
                                                                     "train_success": 1.0}) + "\n"
                                                         for k in range(4)))
    r = run_cli("plot", str(sweep), "--out", str(tmp_path / "out"), "--no-accuracy")
    assert r.returncode == 0, r.stderr
    md = (tmp_path / "out" / "prior_quality.md").read_text()
    assert "not a language model" in md and "| LLMxHRL (ours) | 0.80 | 1 | 0.80 | 300 |" in md


def test_jobs_sharing_a_run_directory_run_once(tmp_path):
    # vanilla builds no prior, so its runs over prior.error_rate share one directory
    r = run_cli("train", "-m", "experiment=prior_quality", *TINY, "train.env_steps=300",
                "eval.episodes=2", "seed=0", "method=vanilla", "prior.error_rate=0.0,0.1,0.2",
                "hydra.launcher.n_jobs=2", f"hydra.sweep.dir={tmp_path}")
    assert r.returncode == 0, r.stderr[-3000:]
    runs = list(tmp_path.rglob("eval.json"))
    assert len(runs) == 1
    rows = (runs[0].parent / "metrics.jsonl").read_text().splitlines()
    assert [json.loads(x)["iteration"] for x in rows] == list(range(1, len(rows) + 1))


def _children(pid: int) -> list[int]:
    out = []
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                if int((p / "stat").read_text().rsplit(")", 1)[1].split()[1]) == pid:
                    out.append(int(p.name))
            except (OSError, IndexError, ValueError):
                pass
    return out


def _alive(pid: int) -> bool:
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_sigterm_to_a_sweep_stops_its_workers(tmp_path):
    """``kill`` on a joblib sweep (or a scheduler ending it) must not leave its worker processes
    training orphaned: SIGTERM stops the sweep as Ctrl-C does."""
    import signal
    import subprocess
    import sys
    import time

    drv = subprocess.Popen([sys.executable, "-m", "llmhrl.cli", "train", "-m", "task=unlock_reach",
                            "method=vanilla", "seed=0,1", "train.env_steps=10000000", "train.progress=false",
                            f"hydra.sweep.dir={tmp_path / 'sw'}"], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and len(list((tmp_path / "sw").glob("*/metrics.jsonl"))) < 2:
        time.sleep(0.5)
    assert len(list((tmp_path / "sw").glob("*/metrics.jsonl"))) == 2, "the two jobs never started training"
    workers = _children(drv.pid)
    workers += [g for c in list(workers) for g in _children(c)]
    assert workers
    drv.send_signal(signal.SIGTERM)
    drv.wait(timeout=60)
    deadline = time.time() + 30
    while time.time() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.5)
    left = [w for w in workers if _alive(w)]
    for w in left:
        os.kill(w, signal.SIGKILL)
    assert not left, f"workers still running after the sweep got SIGTERM: {left}"


def test_the_deployed_policy_curve_holds_each_evaluation_until_the_next(tmp_path):
    from llmhrl.analysis.figures import eval_curve

    rows = [{"env_steps": 100, "eval_success": 0.2}, {"env_steps": 200},
            {"env_steps": 300, "eval_success": 0.8}]
    got = eval_curve(rows, np.array([0, 50, 100, 200, 300, 400]))
    assert np.isnan(got[:2]).all() and got[2:].tolist() == [0.2, 0.2, 0.8, 0.8]
    assert eval_curve([{"env_steps": 100, "train_success": 0.5}], np.array([0, 100])) is None
    # a sweep whose runs evaluated during training is drawn with that curve too
    sweep = tmp_path / "sweep"
    for seed in range(2):
        _synthetic_run(sweep, "unlock_reach", "llmxhrl", seed, 0.9, [0.0, 0.5, 1.0])
        d = next(p for p in sweep.iterdir() if p.name.endswith(f"seed{seed}") and "llmxhrl" in p.name)
        lines = [json.loads(x) for x in (d / "metrics.jsonl").read_text().splitlines()]
        lines[-1]["eval_success"] = 0.5
        (d / "metrics.jsonl").write_text("".join(json.dumps(r) + "\n" for r in lines))
    assert (tmp_path / "fig" / "unlock_reach.png") in make_figures(sweep, tmp_path / "fig")


def test_a_prior_gets_figures_only_for_the_tasks_it_ran_on(tmp_path):
    """Vanilla runs on a task that only one prior ran: the other prior's folder holds no figure of
    vanilla alone under its name."""
    sweep = tmp_path / "sweep"
    for task in ("unlock_reach", "key_corridor_v0"):
        _synthetic_run(sweep, task, "vanilla", 0, 0.2, [0.0, 0.5])
        _synthetic_run(sweep, task, "llmxhrl", 0, 0.9, [0.0, 1.0], prior="minilm(all-MiniLM-L6-v2)")
    _synthetic_run(sweep, "unlock_reach", "llmxhrl", 0, 0.8, [0.0, 1.0], prior="smollm(SmolLM2-135M-Instruct.Q4_1)")
    make_figures(sweep, tmp_path / "fig")
    minilm, smollm = tmp_path / "fig" / "minilm_all-MiniLM-L6-v2", tmp_path / "fig" / "smollm_SmolLM2-135M-Instruct.Q4_1"
    assert (minilm / "unlock_reach.png").is_file() and (minilm / "key_corridor_v0.png").is_file()
    assert (smollm / "unlock_reach.png").is_file()
    assert not (smollm / "key_corridor_v0.png").exists() and not (smollm / "key_corridor_v0.md").exists()
