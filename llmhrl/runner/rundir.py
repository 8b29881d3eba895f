"""What a run directory holds, written the same way by every learner's loop: the run's name,
``eval.json`` (the file that marks a run finished), checkpoints written atomically, and
``metrics.jsonl`` cut back to a checkpoint's iteration on resume."""

from __future__ import annotations

import json
import time
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf

from llmhrl.provenance import code_version
from llmhrl.runner import resolvers

# the checkout's version when this process loaded llmhrl's code: what eval.json records (a run
# that resumes or outlives later commits ran this code, not the HEAD at its end)
LOADED_VERSION = code_version()


def run_name(cfg: DictConfig) -> str:
    """How the console and the log name a run: task/method/prior/s<seed>, the prior as the sweep
    directories name it (``none``, ``simulated0.1``)."""
    prior = resolvers.prior_tag(cfg.prior.name, OmegaConf.select(cfg, "prior.error_rate"), cfg.method.use_prior)
    return f"{cfg.task.name}/{cfg.method.name}/{prior}/s{cfg.seed}"


def write_eval(out: Path, cfg: DictConfig, result: dict, provider, env_steps: int, t0: float) -> dict:
    """Add what the run was (task, method, seed, the prior it trained with) to an evaluation
    and write it as ``eval.json``: the file that marks a run finished."""
    result.update({
        "task": cfg.task.name, "method": cfg.method.name, "seed": int(cfg.seed),
        "skills": OmegaConf.select(cfg, "skills.name", default="planner"),
        "train_env_steps": env_steps, "train_prior": provider.name if provider else None,
        "train_prior_is_language_model": provider.is_language_model if provider else None,
        "train_wall_s": time.perf_counter() - t0,
        "code_version": LOADED_VERSION,
    })
    (out / "eval.json").write_text(json.dumps(result, indent=2))
    return result


def save_atomic(state: dict, path: Path) -> None:
    """``torch.save`` through a temporary file: a killed process never leaves a half-written
    checkpoint."""
    tmp = path.with_suffix(".tmp")
    torch.save(state, tmp)
    tmp.replace(path)


def trim_metrics(path: Path, keep: int) -> None:
    """Keep the first ``keep`` lines of a run's metrics (those of its checkpoint; none when it
    starts afresh), so a resumed run appends where its checkpoint left off."""
    if not path.exists():
        return
    lines = path.read_text().splitlines()[:keep]
    path.write_text("".join(line + "\n" for line in lines))
