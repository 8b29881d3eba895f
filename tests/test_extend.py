"""A task, its skills and a prior added from a user's own directory (examples/switches), without
editing llmhrl: trained and swept from outside the package, and the registry's errors."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from llmhrl import registry

ROOT = Path(__file__).resolve().parents[1]
LLMHRL = str(Path(sys.executable).parent / "llmhrl")
TINY = ["train.env_steps=2000", "eval.episodes=10", "train.progress=false", "train.torch_threads=1",
        "learner.num_envs=4", "learner.rollout_len=32", "learner.minibatch_size=64"]


@pytest.fixture(scope="module")
def example(tmp_path_factory) -> Path:
    """A copy of examples/switches, as a user's directory outside the checkout."""
    path = tmp_path_factory.mktemp("user") / "switches"
    shutil.copytree(ROOT / "examples" / "switches", path)
    return path


def _llmhrl(cwd: Path, *args: str, timeout: int = 600) -> subprocess.CompletedProcess:
    return subprocess.run([LLMHRL, *args], cwd=cwd, capture_output=True, text=True, timeout=timeout)


pytestmark = pytest.mark.xdist_group("extend")


def test_a_users_task_skills_and_prior_train_from_its_own_directory(example):
    r = _llmhrl(example, "train", "--config-dir", "conf", "env=switches", "task=switches",
                "method=llmxhrl", "prior=rule", *TINY)
    assert r.returncode == 0, r.stderr[-3000:]
    run = example / "runs" / "switches" / "llmxhrl" / "rule" / "seed0"
    ev = json.loads((run / "eval.json").read_text())
    assert ev["task"] == "switches" and ev["train_prior"] == "rule" and ev["episodes"] == 10
    assert ev["train_prior_is_language_model"] is False  # a rule is not presented as an LLM
    rows = [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]
    assert rows[0]["prior"] == "rule" and rows[0]["lambda"] > 0.9


def test_a_users_preset_sweeps_with_multirun(example):
    r = _llmhrl(example, "train", "-m", "--config-dir", "conf", "experiment=switches", "seed=0,1",
                "hydra.launcher.n_jobs=1", *TINY)
    assert r.returncode == 0, r.stderr[-3000:]
    done = sorted(p.parent.name for p in (example / "multirun" / "switches").glob("*/eval.json"))
    assert done == ["llmxhrl_seed0", "llmxhrl_seed1", "vanilla_seed0", "vanilla_seed1"]
    r = _llmhrl(example, "results", "multirun/switches", "--out", "results")
    assert r.returncode == 0, r.stderr[-3000:]
    page = (example / "results" / "switches.md").read_text()
    assert "rule" in page and "vanilla" in page and "nor `rule`, by its runs' records" in page  # not an LLM


def test_a_plugin_that_cannot_be_imported_is_named_with_the_fix(example):
    r = _llmhrl(example, "train", "--config-dir", "conf", "env=switches", "task=switches",
                "method=llmxhrl", "prior=rule", "prior.plugin=no_such_module", "seed=7", *TINY, timeout=120)
    assert r.returncode == 2
    assert "prior.plugin=no_such_module cannot be imported" in r.stderr and "PYTHONPATH" in r.stderr
    assert not (example / "runs" / "switches" / "llmxhrl" / "rule" / "seed7" / "metrics.jsonl").exists()


def test_the_registry_names_what_is_registered_and_a_near_name():
    with pytest.raises(registry.UnknownPart, match=r"unknown prior 'minilmm' \(did you mean 'minilm'\?\); "
                                                   r"registered: .*simulated"):
        registry.get("prior", "minilmm", "prior")


def test_a_registered_prior_is_built_by_name_and_a_later_registration_replaces_it(restore_registry):
    from llmhrl.priors.simulated import SimulatedPrior
    from llmhrl.runner import build

    made = []

    @registry.prior("test_constant")
    def first(cfg):
        made.append("first")
        return SimulatedPrior(0.0)

    registry.prior("test_constant", lambda cfg: made.append("second") or SimulatedPrior(0.5))
    cfg = OmegaConf.create({"prior": {"name": "test_constant"}})
    provider = build.prior_provider(cfg)
    assert made == ["second"] and provider.error_rate == 0.5


def test_a_plugin_file_registers_a_task(tmp_path, restore_registry):
    from llmhrl.envs import TASKS, task_env

    plugin = tmp_path / "my_plugin.py"
    plugin.write_text("from llmhrl import registry\n"
                      "registry.task('my_switches', 'switches_copy:SwitchesEnv', env='switches')\n")
    registry.load_plugins(OmegaConf.create({"task": {"plugin": str(plugin)}}))
    assert TASKS["my_switches"][1] == "switches_copy:SwitchesEnv" and task_env("my_switches") == "switches"
    with pytest.raises(registry.UnknownPart, match="task.plugin=.*nothere.py cannot be imported"):
        registry.load_plugins(OmegaConf.create({"task": {"plugin": str(tmp_path / "nothere.py")}}))
