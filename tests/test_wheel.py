"""llmhrl as a researcher installs it: a wheel, installed into a fresh virtualenv, used from a
directory that is not the checkout. The wheel's dependencies are those of this test's
environment (a ``.pth`` line; nothing is downloaded), llmhrl itself only the wheel's."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.xdist_group("wheel")


def _run(argv, cwd, timeout=600, env=None):
    return subprocess.run([str(a) for a in argv], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=env)


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel, built from a copy of the sources (a build leaves build/ where it runs)."""
    src = tmp_path_factory.mktemp("src")
    shutil.copy(ROOT / "pyproject.toml", src)
    shutil.copy(ROOT / "README.md", src)
    shutil.copytree(ROOT / "llmhrl", src / "llmhrl", ignore=shutil.ignore_patterns("__pycache__"))
    out = tmp_path_factory.mktemp("dist")
    r = _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", ".",
              "-w", out], cwd=src)
    assert r.returncode == 0, r.stderr[-3000:]
    (path,) = out.glob("llmhrl-*.whl")
    return path


@pytest.fixture(scope="module")
def venv(wheel, tmp_path_factory) -> Path:
    """A fresh virtualenv holding the wheel; its dependencies from this environment."""
    path = tmp_path_factory.mktemp("venv")
    r = _run([sys.executable, "-m", "venv", "--without-pip", path], cwd=path)
    assert r.returncode == 0, r.stderr
    site = Path(sysconfig.get_path("purelib", vars={"base": str(path), "platbase": str(path)}))
    site.mkdir(parents=True, exist_ok=True)
    # a plain path line: the directory's own .pth files (this checkout's editable llmhrl) are not run
    (site / "deps.pth").write_text(sysconfig.get_path("purelib") + "\n")
    r = _run([path / "bin" / "python", "-m", "pip", "install", "--no-deps", "-q", wheel], cwd=path)
    assert r.returncode == 0, r.stderr[-3000:]
    return path


def test_the_wheel_holds_the_configs_and_the_package_data(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    shipped = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "llmhrl").rglob("*")
                     if p.is_file() and p.suffix in (".yaml", ".npz", ".json", ".gz"))
    assert "llmhrl/conf/config.yaml" in names and "llmhrl/conf/experiment/fig_minigrid_fast.yaml" in names
    assert [p for p in shipped if p not in names] == []  # every config, skill weight and shipped answer


def test_the_installed_wheel_trains_sweeps_and_plots_outside_the_checkout(venv, tmp_path):
    bin_ = venv / "bin"
    env = {"PATH": f"{bin_}:/usr/bin:/bin", "HOME": str(tmp_path), "WANDB_MODE": "disabled",
           "LLMHRL_CACHE_DIR": str(tmp_path / "cache")}
    r = _run([bin_ / "python", "-c", "import llmhrl; print(llmhrl.__file__)"], tmp_path, env=env)
    assert r.stdout.strip().startswith(str(venv)), r.stdout + r.stderr  # the wheel's, not the checkout's
    r = _run([bin_ / "llmhrl", "--version"], tmp_path, env=env)
    assert r.returncode == 0 and r.stdout.strip() == "llmhrl 0.1.0", r.stdout + r.stderr
    r = _run([bin_ / "llmhrl", "--help"], tmp_path, env=env)
    assert r.returncode == 0 and "fig_minigrid" in r.stdout, r.stderr
    tiny = ["train.torch_threads=1", "train.progress=false", "eval.episodes=5"]
    r = _run([bin_ / "llmhrl", "train", "env=minigrid", "method=llmxhrl", "train.env_steps=3000", *tiny],
             tmp_path, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    ev = json.loads((tmp_path / "runs/unlock_reach/llmxhrl/minilm/seed0/eval.json").read_text())
    assert ev["train_prior"].startswith("minilm") and ev["code_version"] == "llmhrl 0.1.0"
    r = _run([bin_ / "llmhrl", "train", "-m", "experiment=fig_minigrid_fast", "seed=0", "method=llmxhrl,vanilla",
              "task=unlock_reach", "train.env_steps=600", "hydra.launcher.n_jobs=1", *tiny], tmp_path, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    sweep = tmp_path / "multirun" / "fig_minigrid_fast"
    assert len(list(sweep.glob("*/eval.json"))) == 2, sorted(p.name for p in sweep.iterdir())
    r = _run([bin_ / "llmhrl", "plot", sweep, "--no-accuracy", "--out", tmp_path / "figures"], tmp_path, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    assert list((tmp_path / "figures").rglob("*.png"))
