"""The README and the docs are tested: every ``llmhrl`` and ``make`` command in their fenced
``bash`` blocks runs as a user would type it, each page's commands in document order in that
page's own working directory, in a tiny form: the same command with overrides appended that
shrink budgets, seeds and episodes (how TorchRL's CI runs every sota-implementation). A page's
commands form one xdist group, so pages run side by side on the test workers.

A command that needs what CI lacks (an API key, a robot, a cluster) is in ``NEEDS`` with the
reason; each such entry is checked to still fail with its documented clear error, and where a
stand-in exists (the loopback LLM server, a local Ray, submitit's local executor) the command also
runs against it.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.llm_server import FakeLLMServer

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))] if (ROOT / "docs").exists() \
    else [ROOT / "README.md"]
BIN = Path(sys.executable).parent

# appended to every documented `llmhrl train` (a key the command already sets is replaced)
TINY_TRAIN = {
    "train.env_steps": "300", "eval.episodes": "2", "train.checkpoint_every": "1",
    "train.checkpoint_interval_s": "0",
    "++learner.num_envs": "2", "++learner.rollout_len": "8", "++learner.minibatch_size": "16",
    "++learner.epochs": "1", "++learner.num_actors": "1", "train.torch_threads": "1",
}
TINY_EPISODES = {"train.episodes": "4"}  # the tabular uArm runs (learner=qlearning)
# a run whose prior is a model behind HTTP (the loopback server; a replay of its answers, which
# must retrace the recorded run's decisions, so the same budget): 300 steps asked it 1,375 questions
TINY_LLM_TRAIN = {"train.env_steps": "100"}
HTTP_PRIORS = {"prior=local", "prior=openai", "prior=litellm", "prior=replay"}
# a sweep: one seed, its jobs one after another in the sweep's own process (joblib's n_jobs=1):
# two worker processes cost about twice the CPU of a tiny sweep (each imports torch, TensorDict
# and TorchRL: 19 s against 9 s for four UnlockReach jobs) on cores the other test worker uses.
# Sweeps that start processes of their own (IMPALA's actors) keep two workers, so a job inside a
# joblib worker is still run by a documented command; the parallel tests of the launcher are in
# test_llm_prior (distinct queries asked once) and test_baselines_sweeps (shared directories, SIGTERM)
TINY_SWEEP = {"seed": "0", "hydra.launcher.n_jobs": "1"}
PARALLEL_SWEEP = {"hydra.launcher.n_jobs": "2"}  # IMPALA (learner=impala, the SkillHack presets)
def _per_type_budgets(size: int) -> dict[str, str]:
    """Every per-type budget of conf/skills/learned.yaml set to ``size`` (a mapping override
    merges into the configured one, so each type is named)."""
    import yaml

    pre = yaml.safe_load((ROOT / "conf/skills/learned.yaml").read_text())["pretrain"]
    out = {}
    for key, sub in (("skills.pretrain.steps", pre), ("skills.pretrain.crafter.steps", pre["crafter"])):
        for t in sub.get("steps") or {}:
            out[f"{key}.{t}"] = str(size)
    return out


TINY_PRETRAIN = {
    "skills.pretrain.env_steps": "512", **_per_type_budgets(256), "skills.pretrain.finetune.types": "[]",
    "skills.pretrain.learner.num_envs": "2", "skills.pretrain.learner.rollout_len": "64",
    "skills.pretrain.learner.minibatch_size": "128", "skills.pretrain.learner.epochs": "1",
    "skills.pretrain.eval_episodes": "2", "skills.pretrain.crafter.env_steps": "256",
    "skills.pretrain.crafter.eval_episodes": "2",
    "train.torch_threads": "1",
}
TINY_OPTIONS = {  # Typer options of the other commands
    "eval": ["--episodes", "2"], "plot": ["--episodes", "2"], "bench": ["--steps", "300"],
    "prior inspect": ["--episodes", "2"], "skills eval": ["--episodes", "2"], "results": ["--episodes", "2"],
}
LOOPBACK_KEY = "sk-loopback-not-a-real-key"

# Commands that need what CI lacks: the reason, and what the test does instead. Each entry must
# still match a documented command (test_needs_list_is_current), and each is checked to fail
# with its documented clear error where it is run for real (test_needs_fail_clearly).
NEEDS = {
    "make install": "sets up the environment CI is running in (.ci/run runs it first)",
    "make test": "the test suite itself (.ci/run runs it)",
    "prior=openai": "OPENAI_API_KEY: run against the loopback LLM server with a dummy key; "
                    "without a key it fails naming the variable",
    "RAY_ADDRESS=": "a Ray cluster: the same sweep runs on a local Ray (RAY_ADDRESS unset), two jobs",
    "hydra/launcher=slurm": "Slurm: the same sweep runs through submitit_local (the plugin Slurm uses, "
                            "with local processes), two jobs, then again to check that it resumes",
    "robot run": "a uArm on a serial port: fails naming the port it could not open",
    "PRIOR=replay": "a recording of the full figure sweeps: the same Makefile path runs with "
                    "PRIOR=local against the loopback server (fig_uarm, FAST=1)",
}


def doc_name(doc: Path) -> str:
    return doc.relative_to(ROOT).as_posix()


def documented_commands() -> list[tuple[str, str]]:
    """(doc path, command) for every llmhrl / make command of the docs' fenced bash blocks."""
    out = []
    for doc in DOCS:
        block = None
        for line in doc.read_text().splitlines():
            if block is None:
                if line.strip().startswith("```bash"):
                    block = []
                continue
            if line.strip().startswith("```"):
                text = "\n".join(block).replace("\\\n", " ")
                for raw in text.splitlines():
                    for cmd in _split(raw):
                        out.append((doc_name(doc), cmd))
                block = None
                continue
            block.append(line)
    return out


def _split(raw: str) -> list[str]:
    """One shell line -> its commands (``a && b``), comments and the venv prefix dropped."""
    line = re.split(r"\s+#\s", " " + raw, maxsplit=1)[0].strip()
    if not line or line.startswith("#"):
        return []
    cmds = [c.strip().replace(".venv/bin/", "") for c in line.split("&&")]
    return [c for c in cmds if re.match(r"^(\w+=\S+\s+)*(llmhrl|make)\b", c)]


def with_overrides(args: list[str], overrides: dict[str, str]) -> list[str]:
    """Set ``key=value`` overrides: replace the command's own value of a key, else append."""
    args = list(args)
    for key, value in overrides.items():
        bare = key.lstrip("+")
        for i, a in enumerate(args):
            if re.match(rf"^\+*{re.escape(bare)}=", a):
                args[i] = f"{a.split('=', 1)[0]}={value}"
                break
        else:
            args.append(f"{key}={value}")
    return args


class Workdir:
    """The shared directory the documented commands run in, one after another, with the
    loopback LLM server and the shared cache that the LLM-prior commands use."""

    def __init__(self, path: Path, server: FakeLLMServer):
        self.path, self.server = path, server
        self.env = {**os.environ, "LLMHRL_CACHE_DIR": str(path / "cache"), "WANDB_MODE": "disabled",
                    "OPENAI_API_KEY": LOOPBACK_KEY}
        self.env.pop("RAY_ADDRESS", None)
        # the local Ray's workers at Ray's default niceness (15) got 5% of a core beside the other
        # test worker: the two-job Ray sweep took 135 s against 19 s with a core free
        self.env["RAY_worker_niceness"] = "0"
        self.ran: dict[tuple, subprocess.CompletedProcess] = {}

    def run(self, argv: list[str], env: dict | None = None, timeout: int = 900):
        key = (tuple(argv), env is None)
        if key in self.ran and env is None:  # two documented commands with one tiny form
            return self.ran[key]
        r = self.ran[key] = self._run(argv, env, timeout)
        return r

    def _run(self, argv, env, timeout):
        return subprocess.run(argv, cwd=self.path, capture_output=True, text=True, timeout=timeout,
                              env=env or self.env)


def tiny(cmd: str, wd: Workdir) -> list[list[str]]:
    """The tiny form(s) of a documented command, as argv lists run in ``wd``."""
    words = shlex.split(cmd)
    env_vars = {}
    while words and re.match(r"^\w+=", words[0]):
        k, v = words.pop(0).split("=", 1)
        env_vars[k] = v
    prog, args = words[0], words[1:]
    if prog == "make":
        return [_tiny_make(args, wd)]
    url = wd.server.url
    args = [a.replace("<date>", _latest_dated_sweep(wd)).replace("NAME", "rule-model")
            .replace("DIR", str(ROOT / "llmhrl/skills/weights/minigrid")) for a in args]
    if any(a in ("prior=local", "prior=openai") for a in args):
        args = with_overrides(args, {"prior.api_base": url})
    if args[0] == "train" and "prior=replay" in args and not any(a.startswith("prior.model=") for a in args):
        # the recording holds several models' answers (the local and openai runs above): replay
        # the local run's, whose tiny run (seed 0, same budget) asked every prompt seed 0 asks
        args = with_overrides(args, {"prior.model": _documented_local_model()})
    if args[0] == "train":
        args = with_overrides(args, TINY_TRAIN)
        if HTTP_PRIORS & set(args):
            args = with_overrides(args, TINY_LLM_TRAIN)
        if "learner=qlearning" in args or "env=uarm" in args:
            args = with_overrides(args, TINY_EPISODES)
        if "-m" in args or "--multirun" in args:
            args = with_overrides(args, TINY_SWEEP)
            if _starts_processes(args):
                args = with_overrides(args, PARALLEL_SWEEP)
            if any(a.startswith("experiment=") for a in args) and not any(a.startswith("method=") for a in args):
                # a figure preset's every method runs in the FAST=1 tiny form of make reproduce-figures
                args = with_overrides(args, {"method": "llmxhrl"})
            if "hydra/launcher=ray_cluster" in args:  # a local Ray, two jobs
                args = with_overrides(args, {"task": "unlock_reach", "method": "vanilla,oracle",
                                             "+hydra.launcher.ray.init.num_cpus": "2"})
                args = [a for a in args if not a.startswith("hydra.launcher.n_jobs=")]
            if "hydra/launcher=slurm" in args:  # the same plugin's local executor, two jobs
                args = [a for a in args if not a.startswith("hydra.launcher.partition=")
                        and not a.startswith("hydra.launcher.n_jobs=")]
                args[args.index("hydra/launcher=slurm")] = "hydra/launcher=submitit_local"
                args = with_overrides(args, {"task": "unlock_reach", "method": "vanilla,oracle"})
                return [[str(BIN / "llmhrl"), *args]] * 2  # the second finds both finished
    elif args[:2] == ["skills", "pretrain"]:
        args = with_overrides(args, TINY_PRETRAIN)
    elif args[:2] == ["prior", "warm"]:  # one goal, one request per context
        args = with_overrides(args, {"prior.mode": "batched"}) + ["--max-goals", "1"]
    else:
        key = " ".join(args[:2]) if args[:2] in (["prior", "inspect"], ["skills", "eval"]) else args[0]
        args = [*args, *TINY_OPTIONS.get(key, [])]
    return [[str(BIN / "llmhrl"), *args]]


def _starts_processes(args: list[str]) -> bool:
    """A sweep whose jobs start processes of their own: IMPALA's actors (``learner=impala``, or a
    SkillHack preset, whose tasks train with it)."""
    return any(a == "learner=impala" or (a.startswith("experiment=") and "skillhack" in a) for a in args)


def _tiny_make(args: list[str], wd: Workdir) -> list[str]:
    target = args[0]
    sweep = " ".join(f"{k}={v}" for k, v in {**TINY_TRAIN, **TINY_SWEEP}.items())
    if target == "pretrain-skills":
        extra = ["SHIP=" + str(wd.path / "shipped"),
                 "ARGS=" + " ".join(f"{k}={v}" for k, v in TINY_PRETRAIN.items())]
    elif target == "prior-quality":  # every error rate, one method, one seed
        extra = [f"ARGS={sweep} method=llmxhrl", "PLOT_ARGS=--episodes 2"]
    elif "FAST=1" in args:  # the Makefile's own PLOT_ARGS (--no-accuracy), as documented; every
        # preset's jobs in two joblib workers (its 44 jobs: 108 s of CPU so, 102 s one after another,
        # and 65 s against 103 s of wall time on an idle machine)
        extra = ["ARGS=" + " ".join(f"{k}={v}" for k, v in {**TINY_TRAIN, **TINY_SWEEP, **PARALLEL_SWEEP}.items())]
    else:
        extra = [f"ARGS={sweep}", "PLOT_ARGS=--episodes 2"]
    user = [a for a in args[1:] if not a.startswith("ARGS=")]
    if target == "reproduce-figures" and not any(a.startswith(("FAST=", "FIGS=", "PRIOR=")) for a in user):
        # the full presets with both priors: the cheapest one (FAST=1 runs every preset's twin)
        user = ["FIGS=fig_uarm", *user]
    if target == "reproduce-figures" and "FIGS=fig_uarm" in user and "FAST=1" not in user:
        extra[0] += " " + " ".join(f"{k}={v}" for k, v in TINY_EPISODES.items())
    if any(a == "PRIOR=replay" for a in user):  # NEEDS: the PRIOR path, against the loopback server
        user = ["PRIOR=local", "FIGS=fig_uarm", "FAST=1"]
        extra[0] += f" prior.api_base={wd.server.url} prior.model=rule-model prior.mode=batched train.episodes=4"
    return ["make", "-f", str(ROOT / "Makefile"), f"VENV={Path(sys.executable).parents[1]}", target,
            *user, *extra]


def _documented_local_model() -> str:
    for _, c in COMMANDS:
        m = re.search(r"prior=local .*prior\.model=(\S+)", c)
        if m and m.group(1) != "NAME":
            return m.group(1)
    raise AssertionError("no documented prior=local run with a model name")


def _latest_dated_sweep(wd: Workdir) -> str:
    dated = sorted(p for p in (wd.path / "multirun").glob("20*") if p.is_dir())
    return dated[-1].name if dated else "NO_DATED_SWEEP_YET"


SKIPPED = ("make install", "make test")
# a page whose commands run in a copy of a directory of the repository (its `cp -r ... && cd`)
PAGE_FILES = {"docs/extending.md": ["examples/switches"]}
# documented commands that must fail here, and the clear error they must fail with
MUST_FAIL = {"robot run": "cannot open the arm's serial port /dev/ttyACM0"}


def _check_after(cmd: str, wd: Workdir) -> None:
    """What a command must have left behind, beyond exiting 0."""
    if "prior export" in cmd:
        assert (wd.path / "answers.jsonl").stat().st_size > 0
    if "prior=replay" in cmd and "-m" in cmd.split():
        import json

        rows = [json.loads(p.read_text().splitlines()[-1]) for p in sorted(wd.path.glob(
            "multirun/*/*/metrics.jsonl")) if "replay" in (json.loads(p.read_text().splitlines()[-1])["prior"] or "")]
        assert rows and all(r["prior_live_calls"] == 0 for r in rows)
    if cmd.split() == ["make", "reproduce-figures", "FAST=1"]:
        _check_fast_figures(wd)
    if cmd.split() in (["make", "reproduce-figures"], ["make", "reproduce-figures", "FIGS=fig_uarm"]):
        pngs = [p.parent.name for p in (wd.path / "figures" / "fig_uarm").rglob("uarm.png")]
        for prior in ("minilm", "simulated"):  # the Makefile's two priors, one figure each
            assert any(d.startswith(prior) for d in pngs), (prior, pngs)
    if "experiment=learned_crafter" in cmd:  # the task's settings on these skills, named in the log
        logs = list((wd.path / "multirun" / "learned_crafter").glob("*/train.log"))
        assert logs and all("conf/_task_skills/make_stone_pickaxe_learned.yaml (task.env_steps=500000, "
                            "learner.gamma=0.997, learner.bootstrap_truncated=False" in p.read_text()
                            for p in logs), logs
    if "hydra/launcher=slurm" in cmd:  # what Slurm would receive: pickled jobs, one run dir each
        sweeps = sorted((wd.path / "multirun").glob("fig_minigrid"))
        assert sweeps and list(sweeps[0].rglob("*_submitted.pkl")), "no pickled submitit job"


COMMANDS = documented_commands()


@pytest.fixture(scope="module")
def server():
    with FakeLLMServer() as s:
        yield s


@pytest.fixture(scope="module")
def workdirs(tmp_path_factory, server):
    """One working directory per page, made when the page's first command runs."""
    made: dict[str, Workdir] = {}

    def get(doc: str) -> Workdir:
        if doc not in made:
            made[doc] = Workdir(tmp_path_factory.mktemp(re.sub(r"\W", "_", doc)), server)
            for src in PAGE_FILES.get(doc, ()):  # what the page's first (shell) command puts there
                shutil.copytree(ROOT / src, made[doc].path, dirs_exist_ok=True)
        return made[doc]

    return get


@pytest.fixture
def workdir(workdirs):
    return workdirs("README.md")


def test_the_docs_have_commands():
    assert len(COMMANDS) >= 10 and any(c.startswith("llmhrl train") for _, c in COMMANDS)


@pytest.mark.slow
@pytest.mark.parametrize("doc,cmd", [pytest.param(d, c, marks=pytest.mark.xdist_group(f"doc:{d}"))
                                     for d, c in COMMANDS], ids=[f"{d}:{c[:70]}" for d, c in COMMANDS])
def test_documented_command_runs_in_tiny_form(doc, cmd, workdirs):
    workdir = workdirs(doc)
    if cmd in SKIPPED:
        pytest.skip(NEEDS[cmd])
    for argv in tiny(cmd, workdir):
        r = workdir.run(argv)
        fail = next((msg for key, msg in MUST_FAIL.items() if key in cmd), None)
        if fail:
            assert r.returncode != 0 and fail in r.stdout + r.stderr, r.stderr[-2000:]
            continue
        assert r.returncode == 0, f"{cmd}\n-> {shlex.join(argv)}\n{r.stdout[-2000:]}\n{r.stderr[-4000:]}"
    _check_after(cmd, workdir)


def test_every_preset_is_run_by_a_documented_command():
    """Each conf/experiment preset is named by a documented command, or is the _fast twin of a
    figure preset that the documented ``make reproduce-figures FAST=1`` runs, or is run by a
    documented make target: so the tiny forms above exercise every preset."""
    documented = " ".join(c for _, c in COMMANDS)
    makefile = (ROOT / "Makefile").read_text()
    fast = "make reproduce-figures" in documented
    missing = []
    for p in sorted((ROOT / "conf/experiment").glob("*.yaml")):
        name = p.stem
        if f"experiment={name}" in documented:
            continue
        if fast and name.endswith("_fast") and name.startswith("fig_"):
            continue
        if f"experiment={name}" in makefile and f"make {name.replace('_', '-')}" in documented:
            continue
        missing.append(name)
    assert missing == []


def test_needs_list_is_current():
    """Every entry of NEEDS still names a documented command: the list stays short and true."""
    documented = " \n ".join(c for _, c in COMMANDS)
    assert [k for k in NEEDS if k not in documented] == []


@pytest.mark.slow
def test_needs_fail_clearly(workdir):
    """Without what they need, these commands fail at once with the documented clear error."""
    no_key = {k: v for k, v in workdir.env.items() if k != "OPENAI_API_KEY"}
    for cmd in [c for _, c in COMMANDS if "prior=openai" in c and "--dry-run" not in c]:  # sends nothing
        argv = [a for a in tiny(cmd, workdir)[0] if not a.startswith("prior.api_base=")]
        r = workdir.run(argv, env=no_key, timeout=120)
        assert r.returncode != 0 and "export OPENAI_API_KEY" in r.stdout + r.stderr, (cmd, r.stderr[-2000:])


def _check_fast_figures(wd: Workdir) -> None:
    """``make reproduce-figures FAST=1`` wrote every figure preset's PNG, PDF and table."""
    presets = sorted(p.stem for p in (ROOT / "conf/experiment").glob("fig_*_fast.yaml"))
    assert presets
    for preset in presets:
        out = wd.path / "figures" / preset
        for ext in ("png", "pdf", "md"):
            assert list(out.rglob(f"*.{ext}")), f"{preset}: no .{ext} in {out}"


def test_fast_figures_are_documented():
    """The documented `make reproduce-figures FAST=1` runs every preset's twin, every plot."""
    assert any(c.split() == ["make", "reproduce-figures", "FAST=1"] for _, c in COMMANDS)
