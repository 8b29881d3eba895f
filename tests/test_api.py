"""The Python API (``llmhrl.train(overrides=[...])``) beside the CLI: the same config, the same
run directory and the same metrics, and the same errors before anything is built."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import llmhrl

ROOT = Path(__file__).resolve().parents[1]
TINY = ["train.env_steps=1500", "eval.episodes=5", "train.progress=false", "train.torch_threads=1",
        "learner.num_envs=4", "learner.rollout_len=32", "learner.minibatch_size=64"]
LEARNING = ("env_steps", "train_success", "lambda", "loss_objective", "loss_critic", "entropy")

pytestmark = pytest.mark.xdist_group("api")


def _rows(run: Path) -> list[dict]:
    return [{k: r[k] for k in LEARNING} for r in map(json.loads, (run / "metrics.jsonl").read_text().splitlines())]


def test_the_api_trains_the_run_the_cli_trains(tmp_path, monkeypatch):
    overrides = ["task=unlock_reach", "method=llmxhrl", "prior=simulated", "seed=3", *TINY]
    cli = tmp_path / "cli"
    cli.mkdir()
    r = subprocess.run([str(Path(sys.executable).parent / "llmhrl"), "train", *overrides], cwd=cli,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    api = tmp_path / "api"
    api.mkdir()
    monkeypatch.chdir(api)
    result = llmhrl.train(overrides)
    rel = Path("runs/unlock_reach/llmxhrl/simulated/seed3")
    assert result["run_dir"] == str((api / rel).resolve())
    assert result["train_prior"].startswith("simulated") and result["train_prior_is_language_model"] is False
    assert _rows(api / rel) == _rows(cli / rel) and len(_rows(api / rel)) >= 2
    cli_eval = json.loads((cli / rel / "eval.json").read_text())
    assert result["success_rate"] == cli_eval["success_rate"]
    again = llmhrl.train(overrides)  # finished: skipped, its result returned
    assert again["success_rate"] == result["success_rate"] and len(_rows(api / rel)) == len(_rows(cli / rel))


def test_the_api_composes_a_users_config_dir_and_trains_into_out(tmp_path, monkeypatch, restore_registry):
    user = tmp_path / "switches"
    shutil.copytree(ROOT / "examples" / "switches", user)
    monkeypatch.chdir(user)  # the plugin module beside the configs, as on the command line
    cfg = llmhrl.compose(["env=switches", "task=switches", "prior=rule"], config_dir="conf")
    assert (cfg.env.name, cfg.task.env_steps, cfg.prior.name) == ("switches", 100000, "rule")
    result = llmhrl.train(["env=switches", "task=switches", "method=llmxhrl", "prior=rule", *TINY],
                          out=tmp_path / "mine", config_dir="conf")
    assert result["task"] == "switches" and (tmp_path / "mine" / "eval.json").exists()


def test_bad_input_to_the_api_fails_before_a_run_directory_is_made(tmp_path, monkeypatch):
    from hydra.errors import ConfigCompositionException

    from llmhrl.errors import UserError

    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigCompositionException, match="learner.gama"):
        llmhrl.train(["learner.gama=0.9"])
    with pytest.raises(UserError, match="learner"):
        llmhrl.train(["+learner.not_a_key=1", *TINY])
    with pytest.raises(TypeError, match="list of strings"):
        llmhrl.train("env=minigrid")
    with pytest.raises(NotADirectoryError, match="config_dir=nowhere"):
        llmhrl.compose([], config_dir="nowhere")
    assert not (tmp_path / "runs").exists()
