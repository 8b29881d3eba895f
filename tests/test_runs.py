"""Runs end to end: run directory contents, determinism, exact resume, CLI train/eval/multirun."""

import json
import time
import pytest
import torch

from llmhrl.learners import rollout
from llmhrl.runner import build, machine
from llmhrl.runner.train import train
from tests.conftest import TINY, crash_on, run_cli

VOLATILE = {"steps_per_s"}


def _metrics(d):
    rows = [json.loads(line) for line in (d / "metrics.jsonl").read_text().splitlines()]
    return [{k: v for k, v in r.items() if k not in VOLATILE} for r in rows]


def _eval_raw(d):
    return json.loads((d / "eval.json").read_text())


def _eval(d):
    e = _eval_raw(d)
    e.pop("train_wall_s")
    return e


def test_run_directory_and_eval_without_prior(tiny_cfg, tmp_path):
    cfg = tiny_cfg("prior=simulated")
    result = train(cfg, tmp_path)
    for name in ("config.yaml", "metrics.jsonl", "checkpoint.pt", "eval.json"):
        assert (tmp_path / name).exists()
    row = _metrics(tmp_path)[-1]
    for k in ("env_steps", "hl_steps", "train_success", "train_return", "lambda",
              "prior_queries", "prior"):
        assert k in row
    assert row["prior_queries"] > 0 and row["prior"].startswith("simulated")
    assert row["env_steps"] >= 1500
    for k in ("success_rate", "mean_return", "env_steps", "episodes"):
        assert k in result
    assert result["prior_queries"] == 0 and result["lambda"] == 0.0 and result["prior"] is None
    assert result["train_prior_is_language_model"] is False
    # what the agent chose in evaluation: its most chosen skills by name, shares of its decisions
    shares = result["skills_chosen"]
    skills = build.option_env(cfg).library.descriptions
    assert 0 < len(shares) <= 5 and set(shares) <= set(skills)
    assert list(shares.values()) == sorted(shares.values(), reverse=True)
    assert 0 < sum(shares.values()) <= 1.0001


def test_same_seed_same_metrics(tiny_cfg, tmp_path):
    cfg = tiny_cfg("prior=simulated")
    train(cfg, tmp_path / "a")
    train(cfg, tmp_path / "b")
    assert _metrics(tmp_path / "a") == _metrics(tmp_path / "b")
    assert _eval(tmp_path / "a") == _eval(tmp_path / "b")
    other = tiny_cfg("prior=simulated", "seed=1")
    train(other, tmp_path / "c")
    assert _metrics(tmp_path / "a") != _metrics(tmp_path / "c")


def test_a_checkpoint_resumes_only_the_run_that_wrote_it(tiny_cfg, tmp_path, monkeypatch):
    """Started again in its directory with another method, the run is refused and its checkpoint
    kept (it once resumed llmxhrl's checkpoint as a vanilla run); under other settings of how it
    runs (evaluation, progress, threads, checkpoint interval) it resumes."""
    from llmhrl.errors import CheckpointMismatch

    cfg = tiny_cfg("prior=simulated", "train.checkpoint_every=1", "train.env_steps=3000")
    undo = crash_on(monkeypatch, rollout.Collector, "collect", 3)
    with pytest.raises(KeyboardInterrupt):
        train(cfg, tmp_path / "run")
    undo()
    ckpt = (tmp_path / "run" / "checkpoint.pt").read_bytes()
    for other, says in ((("method=vanilla",), "method.name: 'llmxhrl' -> 'vanilla'"),
                        (("seed=1",), "seed: 0 -> 1"),
                        (("prior.error_rate=0.3",), "prior.error_rate: 0.1 -> 0.3")):
        with pytest.raises(CheckpointMismatch, match=says):
            train(tiny_cfg("prior=simulated", "train.checkpoint_every=1", "train.env_steps=3000", *other),
                  tmp_path / "run")
        assert (tmp_path / "run" / "checkpoint.pt").read_bytes() == ckpt
        assert "error_rate: 0.1" in (tmp_path / "run" / "config.yaml").read_text()
    done = train(tiny_cfg("prior=simulated", "train.checkpoint_every=1", "train.env_steps=3000",
                          "eval.episodes=2", "train.checkpoint_interval_s=5", "train.progress=true"),
                 tmp_path / "run")
    assert done["episodes"] == 2 and "resumed from its checkpoint" in (tmp_path / "run" / "train.log").read_text()
    # finished, it is skipped for itself, and not for another run
    assert train(cfg, tmp_path / "run") == done
    with pytest.raises(CheckpointMismatch, match="holds a finished run started with other settings"):
        train(tiny_cfg("prior=simulated", "train.checkpoint_every=1", "train.env_steps=3000",
                       "method=vanilla"), tmp_path / "run")


def test_interrupted_run_resumes_to_the_same_result(tiny_cfg, tmp_path, monkeypatch):
    cfg = tiny_cfg("prior=simulated", "train.checkpoint_every=2", "train.env_steps=3000")
    train(cfg, tmp_path / "full")

    undo = crash_on(monkeypatch, rollout.Collector, "collect", 6)
    with pytest.raises(KeyboardInterrupt):
        train(cfg, tmp_path / "cut")
    assert not (tmp_path / "cut" / "eval.json").exists()
    # a run stopped before its evaluation is named from its config, with how far it got
    from llmhrl.analysis.summary import summarize

    part = summarize(tmp_path / "cut")
    assert not part["finished"] and part["eval_success"] is None and part["budget"] == 3000
    assert (part["task"], part["method"], part["seed"]) == (cfg.task.name, cfg.method.name, cfg.seed)
    assert 0 < part["train_env_steps"] < 3000
    from typer.testing import CliRunner

    from llmhrl.cli import app

    table = CliRunner().invoke(app, ["summary", str(tmp_path / "cut")]).output
    assert "not evaluated (" in table and "of 3,000 steps; stopped, last iteration " in table
    assert "None" not in table
    for bad, says in ((tmp_path / "nowhere", "is not a directory"), (tmp_path / "empty", "no runs under")):
        (tmp_path / "empty").mkdir(exist_ok=True)
        r = CliRunner().invoke(app, ["summary", str(tmp_path / "cut"), str(bad)], env={"COLUMNS": "400"})
        # the command's UserError (CliRunner calls the command, not the app that prints it;
        # test_config runs the real command line and reads its one Error line)
        assert r.exit_code != 0 and says in str(r.exception), (r.output, r.exception)
    undo()
    # the wall time adds up over the run's starts: the checkpoint carries what came before
    ckpt = tmp_path / "cut" / "checkpoint.pt"
    state = torch.load(ckpt, weights_only=False)
    assert 0 < state["wall_s"] < 600
    state["wall_s"] = 1000.0
    torch.save(state, ckpt)
    train(cfg, tmp_path / "cut")
    assert 1000 < _eval_raw(tmp_path / "cut")["train_wall_s"] < 1600
    done = CliRunner().invoke(app, ["summary", str(tmp_path / "cut")]).output.splitlines()[-1]
    assert done.split(" | ")[4] == f"{_eval_raw(tmp_path / 'cut')['success_rate']:.2f}", done
    # the run's own log says what happened in its directory, in order (not under Hydra here: the
    # run opens train.log itself)
    log = (tmp_path / "cut" / "train.log").read_text()
    marks = ["started afresh", "stopped by KeyboardInterrupt; the same command resumes from its last checkpoint",
             # in the 6th iteration; checkpoints every 2
             "resumed from its checkpoint at iteration 4", "1000 s of training before",
             "evaluation: success"]
    at = [log.find(m) for m in marks]
    assert -1 not in at and at == sorted(at), log
    assert "prior simulated(error_rate=0.1) (not a language model)" in log
    assert "unlock_reach/llmxhrl/simulated0.1/s0: started afresh" in log  # named as its sweep directory
    # progress lines, though train.progress is off here: each start ends on one, the stopped start
    # too, at the step it reached (whatever the wall clock let through before it)
    lines = [ln for ln in log.splitlines() if "steps (" in ln]
    assert len(lines) >= 2 and lines[-1].split(": ")[-1].startswith("3000/3000 steps (100%)"), log
    stop = log.index("stopped by KeyboardInterrupt")
    assert any(log.index(ln) < stop for ln in lines), log  # the stopped start's last line
    done = summarize(tmp_path / "cut")
    assert done["finished"] and done["budget"] == 3000 and done["task"] == cfg.task.name
    assert _metrics(tmp_path / "full") == _metrics(tmp_path / "cut")
    assert _eval(tmp_path / "full") == _eval(tmp_path / "cut")



def test_cli_train_then_eval(tmp_path):
    run = tmp_path / "run"
    r = run_cli("train", "task=key_corridor_v1", "prior=simulated", *TINY, "eval.episodes=6", "seed=1",
                f"hydra.run.dir={run}")
    assert r.returncode == 0, r.stderr[-2000:]
    done = json.loads((run / "eval.json").read_text())
    assert done["task"] == "key_corridor_v1"
    # the printed summary: the evaluation's success and episodes, the steps trained, the prior
    said = json.loads(r.stdout.strip().splitlines()[-1])
    assert said["success_rate"] == done["success_rate"] and said["eval_episodes"] == 6
    assert said["train_env_steps"] == done["train_env_steps"]
    assert said["train_prior"] == "simulated(error_rate=0.1)" and "env_steps" not in said
    # by default as the run's own final evaluation: its episodes, sampling and seed, so the same
    # numbers (llmhrl eval once took argmax actions, seed 0 and 100 episodes: another evaluation)
    r = run_cli("eval", str(run))
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout)
    assert out["episodes"] == 6 and out["prior_queries"] == 0
    assert (out["greedy"], out["eval_seed"]) == (False, 1)
    for key in ("success_rate", "mean_return", "mean_decisions", "env_steps", "skills_chosen"):
        assert out[key] == done[key], key
    r = run_cli("eval", str(run), "--episodes", "3", "--greedy", "--seed", "5")
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout)
    assert (out["episodes"], out["greedy"], out["eval_seed"]) == (3, True, 5)
    r = run_cli("eval", str(tmp_path / "nowhere"))
    assert r.returncode != 0 and "finished llmhrl run directory" in (r.stderr + r.stdout)


def test_cli_multirun_sweep(tmp_path):
    r = run_cli("train", "-m", "seed=0,1", "method=llmxhrl,vanilla", "prior=simulated", *TINY,
             "eval.episodes=2", f"hydra.sweep.dir={tmp_path}")
    assert r.returncode == 0, r.stderr[-2000:]
    evals = sorted(tmp_path.glob("*/eval.json"))
    assert len(evals) == 4
    assert (tmp_path / "multirun.yaml").exists()
    methods = sorted(json.loads(p.read_text())["method"] for p in evals)
    assert methods == ["llmxhrl", "llmxhrl", "vanilla", "vanilla"]


def test_runs_are_listed_in_job_order(tmp_path):
    """A sweep of 12 jobs is listed 0, 1, 2, ..., 10, 11 (not 0, 1, 10, 11, 2): numbers in the
    directory names compare as numbers, at every level, for summary, plot and results alike."""
    from llmhrl.analysis.summary import find_runs

    names = [f"{i}_unlock_reach_vanilla_none_seed{i % 3}" for i in range(12)]
    for n in reversed(names):
        (tmp_path / "sweep" / n).mkdir(parents=True)
        (tmp_path / "sweep" / n / "eval.json").write_text("{}")
    for seed in (10, 2):
        (tmp_path / "runs" / f"seed{seed}").mkdir(parents=True)
        (tmp_path / "runs" / f"seed{seed}" / "metrics.jsonl").write_text("")
    assert [p.name for p in find_runs(tmp_path / "sweep")] == names
    assert [p.name for p in find_runs(tmp_path)] == ["seed2", "seed10", *names]
    from llmhrl.analysis.figures import _walk  # what plot and results read, in the same order

    assert [d.name for d, _ in _walk([tmp_path / "sweep", tmp_path / "runs"])] == ["seed2", "seed10", *names]


def test_wandb_logger_runs_disabled(tiny_cfg, tmp_path):
    cfg = tiny_cfg("prior=simulated", "logger=wandb", "logger.mode=disabled")
    result = train(cfg, tmp_path)
    assert result["episodes"] == 3 and (tmp_path / "metrics.jsonl").exists()


def test_a_resumed_run_logs_into_its_wandb_run(tiny_cfg, tmp_path, monkeypatch):
    """The wandb run's id is kept in the run directory: after a restart the run goes on in the
    same wandb run, not in a second one holding the steps after the restart alone."""
    monkeypatch.delenv("WANDB_MODE", raising=False)
    cfg = tiny_cfg("prior=simulated", "logger=wandb", "logger.mode=offline", "train.checkpoint_every=1")
    undo = crash_on(monkeypatch, rollout.Collector, "collect", 3)
    with pytest.raises(KeyboardInterrupt):
        train(cfg, tmp_path)
    undo()
    run_id = (tmp_path / "wandb_run_id").read_text()
    train(cfg, tmp_path)
    assert (tmp_path / "wandb_run_id").read_text() == run_id
    # one offline directory per start, each of the same run (offline-run-<time>-<id>[-1])
    starts = sorted(p.name for p in (tmp_path / "wandb").glob("offline-run-*"))
    assert len(starts) == 2 and all(f"-{run_id}" in name for name in starts), (run_id, starts)


def test_steps_to_success_by_hand():
    from llmhrl.analysis.summary import steps_to_success

    rows = [{"env_steps": 100 * i, "train_success": s}
            for i, s in enumerate([0.0, None, 0.7, 0.9, 1.0, 0.95, 1.0])]
    assert steps_to_success(rows, 0.9) == 500  # mean(0.9, 1.0, 0.95) is the first >= 0.9
    assert steps_to_success(rows, 0.99) is None


def test_steps_to_success_weighs_iterations_by_their_episodes():
    """One lucky early episode is not 100%: iterations weigh by the episodes they ended, and a
    window needs 10 of them."""
    from llmhrl.analysis.summary import steps_to_success

    # (cumulative episodes, success of the iteration's episodes)
    it = [(1, 1.0), (1, None), (17, 0.0), (33, 0.5), (49, 0.75), (65, 1.0), (81, 1.0)]
    rows = [{"env_steps": 100 * (i + 1), "episodes": e, "train_success": s} for i, (e, s) in enumerate(it)]
    # weighted: (0 + 8 + 12) / 48 = 0.42 at step 500, (8 + 12 + 16) / 48 = 0.75 at 600; the
    # first windows (1 and 17 episodes, of which the lucky one) stay below 0.5
    assert steps_to_success(rows, 0.5) == 600
    assert steps_to_success(rows, 0.9) == 700  # (12 + 16 + 16) / 48 = 0.92
    assert steps_to_success(rows, 0.95) is None
    lucky = [{"env_steps": 100, "episodes": 1, "train_success": 1.0},
             {"env_steps": 200, "episodes": 2, "train_success": 1.0},
             {"env_steps": 300, "episodes": 3, "train_success": 1.0}]
    assert steps_to_success(lucky, 0.9) is None  # 3 episodes: too few to say


def test_steps_to_success_of_one_row_per_episode_reads_the_last_ten_episodes():
    """Tabular Q-learning logs a row per episode: three rows are three episodes, so the average
    reaches back to hold ten of them (it found no step at all before)."""
    from llmhrl.analysis.summary import steps_to_success

    wins = [0, 1, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]
    rows = [{"env_steps": 20 * (i + 1), "episodes": i + 1, "train_success": float(w)} for i, w in enumerate(wins)]
    # episodes 1-10 hold 8 wins, 2-11 hold 9: the first 90%, at episode 11
    assert steps_to_success(rows, 0.9) == 220
    assert steps_to_success(rows, 1.0) == 260  # episodes 4-13, after the last loss
    assert steps_to_success(rows[:9], 0.5) is None  # nine episodes in all


def test_force_retrains_instead_of_resuming(tiny_cfg, tmp_path, monkeypatch):
    train(tiny_cfg("prior=simulated"), tmp_path)
    first = _metrics(tmp_path)
    real, calls = rollout.Collector.collect, []

    def counting(self, *a, **k):
        calls.append(1)
        return real(self, *a, **k)

    monkeypatch.setattr(rollout.Collector, "collect", counting)
    train(tiny_cfg("prior=simulated", "train.force=true"), tmp_path)
    assert len(calls) == len(first) > 1  # every iteration ran again, none resumed
    assert _metrics(tmp_path) == first  # same seed, same metrics


@pytest.mark.parametrize("greedy", [False, True])
def test_evaluation_does_not_depend_on_how_many_episodes_run_at_once(tiny_cfg, greedy):
    from llmhrl.runner.evaluate import evaluate

    cfg = tiny_cfg()
    torch.manual_seed(0)
    learner = build.learner(cfg, build.option_env(cfg))
    results = []
    for width in (1, 3, 7):
        cfg.eval.batch = width
        envs = build.eval_envs(cfg)
        assert len(envs) == min(width, cfg.eval.episodes)
        results.append(evaluate(envs, learner, 7, greedy, seed=2))
    assert results[0]["episodes"] == 7
    assert results[0] == results[1] == results[2]


def test_eval_json_names_the_code_the_process_loaded(tiny_cfg, tmp_path, monkeypatch):
    """A run that outlives a commit (or resumes across one) records the version its process
    loaded, not the checkout's HEAD when it finishes."""
    from llmhrl import provenance
    from llmhrl.runner import rundir

    provenance.code_version.cache_clear()
    monkeypatch.setattr(provenance.subprocess, "run", lambda *a, **k: type(
        "R", (), {"stdout": "0000000\n" if "rev-parse" in a[0] else ""})())
    assert provenance.code_version() == "0000000"  # the HEAD now, after a commit
    result = train(tiny_cfg("method=oracle", "eval.episodes=1"), tmp_path)
    provenance.code_version.cache_clear()
    assert result["code_version"] == rundir.LOADED_VERSION != "0000000"
    assert json.loads((tmp_path / "eval.json").read_text())["code_version"] == rundir.LOADED_VERSION


def test_crowded_cores_are_named_before_a_run_of_several_threads():
    # what others use now, measured; a busy loop in a child process is about one core
    import subprocess
    import sys

    assert machine.crowded(1, cores=2, busy=5.0, machine=2) is None  # one thread spins on nobody
    assert machine.crowded(2, cores=2, busy=0.1, machine=2) is None  # an idle machine
    assert machine.crowded(2, cores=2, busy=0.6, machine=2) is None  # less than a core of others' work
    assert machine.crowded(2, cores=2, busy=1.0, machine=2) is not None  # one other busy process
    assert machine.crowded(4, cores=16, busy=3.0, machine=16) is None  # room beside the others
    msg = machine.crowded(2, cores=2, busy=2.0, machine=2)
    assert "2 torch threads on 2 cores" in msg and "train.torch_threads=1" in msg
    assert "train.torch_threads=4" in machine.crowded(8, cores=8, busy=4.0, machine=8)
    # a Slurm job's 8 cores of a busy 64-core node: the node's load says nothing about them
    assert machine.crowded(8, cores=8, busy=60.0, machine=64) is None

    import os

    # the other test worker's load comes and goes between its tests: the quietest of a few
    # readings without the spin against the busiest of a few with it (one pair of readings failed
    # when that worker went idle between them: 1.15 cores with the spin against 1.00 without)
    idle = min(machine.busy_cores(0.2) for _ in range(3))
    if idle + 1.0 > (os.cpu_count() or 1):  # no whole core free: the spin would share one and not show
        pytest.skip(f"the machine is busy ({idle:.1f} of {os.cpu_count()} cores): no free core to measure a spin on")
    spin = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.3)
        busy = max(machine.busy_cores(0.3) for _ in range(3))
        assert busy > idle + 0.5, (busy, idle)
    finally:
        spin.kill()


def test_a_crowded_run_says_so_in_its_log(tiny_cfg, tmp_path, monkeypatch):
    monkeypatch.setattr(machine, "set_threads", lambda n: None)  # keep this test worker's threads
    monkeypatch.setattr(machine.os, "sched_getaffinity", lambda pid: {0, 1}, raising=False)
    monkeypatch.setattr(machine.os, "cpu_count", lambda: 2)
    for used, name in ((2.0, "busy"), (0.0, "idle")):
        monkeypatch.setattr(machine, "busy_cores", lambda used=used: used)  # what others use now
        train(tiny_cfg("train.torch_threads=2", "prior=simulated"), tmp_path / name)
    busy = (tmp_path / "busy" / "train.log").read_text()
    assert "WARNING" in busy and "2 torch threads on 2 cores of which other processes keep 2.0 busy" in busy
    assert "WARNING" not in (tmp_path / "idle" / "train.log").read_text()


def test_evaluation_during_training_leaves_training_as_it_was(tiny_cfg, tmp_path, monkeypatch):
    """eval.every: the deployed policy's success in metrics.jsonl at each multiple of the
    interval and at the end, in envs of its own (learned skills sample their actions), so the
    training metrics and the final evaluation are those of a run without it; a resumed run
    gives the same evaluations."""
    base = ("prior=simulated", "skills=learned", "train.env_steps=2000", "train.checkpoint_every=2")
    train(tiny_cfg(*base), tmp_path / "plain")
    cfg = tiny_cfg(*base, "eval.every=500", "eval.every_episodes=3")
    train(cfg, tmp_path / "evals")
    rows = _metrics(tmp_path / "evals")
    with_eval = [r for r in rows if "eval_success" in r]
    crossed = [r for i, r in enumerate(rows)
               if r["env_steps"] // 500 > (rows[i - 1]["env_steps"] if i else 0) // 500 or i == len(rows) - 1]
    assert with_eval == crossed and len(with_eval) >= 4
    for r in with_eval:
        assert 0.0 <= r["eval_success"] <= 1.0 and r["eval_episodes"] == 3 and r["eval_decisions"] >= 1
    stripped = [{k: v for k, v in r.items() if not k.startswith("eval_")} for r in rows]
    assert stripped == _metrics(tmp_path / "plain")
    assert _eval(tmp_path / "evals") == _eval(tmp_path / "plain")

    undo = crash_on(monkeypatch, rollout.Collector, "collect", 6)
    with pytest.raises(KeyboardInterrupt):
        train(cfg, tmp_path / "cut")
    undo()
    train(cfg, tmp_path / "cut")
    assert _metrics(tmp_path / "cut") == rows


@pytest.mark.parametrize("bad", ["eval.every=-5", "eval.every_episodes=0", "eval.every=1k"])
def test_a_bad_evaluation_interval_is_refused_by_name(tiny_cfg, bad):
    from hydra.errors import ConfigCompositionException

    from llmhrl.errors import UserError

    key = bad.split("=")[0]
    if bad.endswith("1k"):  # a wrong type: Hydra's error when it composes, naming the key
        with pytest.raises(ConfigCompositionException) as e:
            tiny_cfg(bad)
        assert f"full_key: {key}" in str(e.value.__cause__)
        return
    with pytest.raises(UserError, match=key.replace(".", r"\.")):
        build.check(tiny_cfg(bad))


def test_a_run_with_the_time_observation_feeds_it_to_the_learner(tiny_cfg, tmp_path):
    # env.time_obs was tested on the option env; here a whole run: the learner embeds `time`,
    # the run differs from one without it, and its evaluation runs with it too
    plain, timed = tiny_cfg("prior=simulated"), tiny_cfg("prior=simulated", "env.time_obs=true")
    train(plain, tmp_path / "plain")
    train(timed, tmp_path / "timed")

    def embedded(d):
        common = torch.load(d / "checkpoint.pt", weights_only=False)["learner"]["common"]
        return any(k.endswith("encoder.embeds.time.weight") for k in common)

    assert embedded(tmp_path / "timed") and not embedded(tmp_path / "plain")
    assert _metrics(tmp_path / "timed") != _metrics(tmp_path / "plain")
    assert "success_rate" in _eval_raw(tmp_path / "timed")


def test_eval_of_a_directory_above_runs_names_the_runs_below_it(tmp_path):
    from llmhrl.runner.eval_run import evaluate_run

    for seed in range(5):  # what a sweep leaves: run directories with their checkpoints
        run = tmp_path / "sweep" / f"{seed}_unlock_reach_vanilla_none_seed{seed}"
        run.mkdir(parents=True)
        for name in ("metrics.jsonl", "checkpoint.pt", "config.yaml"):
            (run / name).write_text("")
    with pytest.raises(FileNotFoundError, match=r"It holds 5 runs below it: .*0_unlock_reach_vanilla_none_seed0, "
                                                r".*1_unlock_reach_.*\(2 more\)"):
        evaluate_run(tmp_path / "sweep")
    with pytest.raises(FileNotFoundError) as e:
        evaluate_run(tmp_path / "nowhere")
    assert "below it" not in str(e.value)


def test_a_run_with_other_skills_or_learner_gets_its_own_directory():
    """The documented `llmhrl train task=unlock_reach learner=impala` (SkillHack page) and
    `... skills=learned` (skills page) beside the README's `llmhrl train env=minigrid method=llmxhrl`
    in one checkout: each has its own run directory (they shared one, and the second was refused
    as another run's checkpoint), and its log names it the same way."""
    from hydra import compose, initialize_config_dir

    from llmhrl.runner.conf import CONF_DIR
    from llmhrl.runner.rundir import run_name

    def run_dir(*overrides):
        with initialize_config_dir(CONF_DIR, version_base="1.3"):
            cfg = compose("config", overrides=list(overrides), return_hydra_config=True)
        return cfg.hydra.run.dir, run_name(cfg)

    assert run_dir("task=unlock_reach") == ("runs/unlock_reach/llmxhrl/minilm/seed0", "unlock_reach/llmxhrl/minilm/s0")
    assert run_dir("task=unlock_reach", "learner=impala")[0] == "runs/unlock_reach/llmxhrl-impala/minilm/seed0"
    assert run_dir("task=key_corridor_v1", "skills=learned", "learner=impala") == (
        "runs/key_corridor_v1/llmxhrl-learned-impala/minilm/seed0", "key_corridor_v1/llmxhrl-learned-impala/minilm/s0")
    assert run_dir("env=uarm", "task=swap_blocks", "learner=qlearning")[0] == \
        "runs/swap_blocks/llmxhrl-qlearning/minilm/seed0"
