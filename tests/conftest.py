"""Shared fixtures: composed configs with tiny budgets."""

import os
import subprocess
import sys

import pytest
import torch
from hydra import compose, initialize_config_dir

from llmhrl.runner.conf import CONF_DIR

os.environ.setdefault("WANDB_MODE", "disabled")
# One thread per test process: `make test` runs two workers on a two-core machine, and a worker's
# torch ops (or a run's, or a subprocess's) on two threads each would oversubscribe the cores; a
# PPO update measured 2.7x slower that way. Subprocesses inherit the variable.
os.environ.setdefault("OMP_NUM_THREADS", "1")
torch.set_num_threads(int(os.environ["OMP_NUM_THREADS"]))

TINY = [
    "train.env_steps=1500", "train.progress=false", "eval.episodes=3", "train.checkpoint_interval_s=0",
    "train.torch_threads=1",
    # ++: also for learners without these fields (qlearning), which ignore them
    "++learner.num_envs=4", "++learner.rollout_len=8", "++learner.minibatch_size=16", "++learner.epochs=1",
]


def make_cfg(*overrides: str):
    with initialize_config_dir(CONF_DIR, version_base="1.3"):
        return compose("config", overrides=list(overrides))


@pytest.fixture
def tiny_cfg():
    def _make(*overrides: str):
        return make_cfg(*TINY, *overrides)

    return _make


def run_cli(*args, timeout=300):
    """Run ``llmhrl`` in a subprocess, as a user would."""
    return subprocess.run([sys.executable, "-m", "llmhrl.cli", *args], capture_output=True,
                          text=True, timeout=timeout)


def crash_on(monkeypatch, cls, method: str, call: int):
    """Make ``cls.method`` raise KeyboardInterrupt on its ``call``-th call (a killed run);
    returns the undo function that restores the real method."""
    real = getattr(cls, method)
    calls = {"n": 0}

    def crash(self, *a, **k):
        calls["n"] += 1
        if calls["n"] == call:
            raise KeyboardInterrupt
        return real(self, *a, **k)

    monkeypatch.setattr(cls, method, crash)
    return lambda: monkeypatch.setattr(cls, method, real)


def pytest_collection_modifyitems(config, items):
    """Under ``pytest -n N --dist loadgroup`` (make test) a test file runs on one worker, as with
    ``--dist loadfile``, except where a test names its own ``xdist_group`` (each documented
    page's commands are one group, so pages of the README test run side by side)."""
    for item in items:
        if item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::", 1)[0]))


@pytest.fixture
def restore_registry():
    """The registry, the task table and gymnasium's ids as they were before the test: a test that
    loads a user's plugin in this process leaves no task behind for the tests after it."""
    import gymnasium as gym

    from llmhrl import envs, registry

    tasks, family = dict(envs.TASKS), dict(envs._FAMILY)
    makers = {k: dict(v) for k, v in registry._MAKERS.items()}
    loaded, ids, modules = set(registry._LOADED), set(gym.registry), set(sys.modules)
    yield
    envs.TASKS.clear(), envs.TASKS.update(tasks)
    envs._FAMILY.clear(), envs._FAMILY.update(family)
    for kind, made in makers.items():
        registry._MAKERS[kind].clear(), registry._MAKERS[kind].update(made)
    registry._LOADED.clear(), registry._LOADED.update(loaded)
    for env_id in set(gym.registry) - ids:
        del gym.registry[env_id]
    for name in set(sys.modules) - modules:
        if name == "switches" or name.startswith("llmhrl_plugin_"):
            del sys.modules[name]
