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
from llmhrl.runner.conf import leaves

# the checkout's version when this process loaded llmhrl's code: what eval.json records (a run
# that resumes or outlives later commits ran this code, not the HEAD at its end)
LOADED_VERSION = code_version()


def run_name(cfg: DictConfig) -> str:
    """How the console and the log name a run: task/method/prior/s<seed>, the prior as the sweep
    directories name it (``none``, ``simulated0.1``)."""
    prior = resolvers.prior_tag(cfg.prior.name, OmegaConf.select(cfg, "prior.error_rate"), cfg.method.use_prior,
                                OmegaConf.select(cfg, "prior.answers"))
    variant = resolvers.run_variant(OmegaConf.select(cfg, "skills.name", default="planner"),
                                    OmegaConf.select(cfg, "learner.name", default="ppo"))
    return f"{cfg.task.name}/{cfg.method.name}{variant}/{prior}/s{cfg.seed}"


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


# settings that change how a run is carried out, not what it computes: a checkpoint resumes under
# other values of these (a sweep moved to other machines, a longer evaluation, quieter logs)
_RESUMES_UNDER = {"train.progress", "train.force", "train.checkpoint_every",
                  "train.checkpoint_interval_s", "train.torch_threads", "train.device"}
_RESUMES_UNDER_SECTIONS = ("eval.", "logger.")
# a prior's settings of how it is reached, not what it answers (a server that moved, a key in
# another variable, prior.on_failure=skip after the server went away, as its error suggests)
_PRIOR_OPERATIONAL = {"api_base", "api_key_env", "on_failure", "timeout", "retries", "backoff",
                      "max_backoff", "concurrency", "cache", "cache_dir", "cache_size_gb",
                      "preflight", "verbose", "threads", "device", "batch_size", "shipped"}


def clash_text(clash: list[str], show: int = 4) -> str:
    """The first settings of a :func:`config_clash`, and how many more."""
    more = f" and {len(clash) - show} more" if len(clash) > show else ""
    return f"{'; '.join(clash[:show])}{more}"


def config_clash(started: dict, now: dict, uses_prior: bool) -> list[str]:
    """The settings in which a run's config of now differs from the one its checkpoint was
    started with (``old -> new``), leaving out those under which a run may resume; settings
    that only one of them has (a config written by other code) are not compared. Without a
    prior (vanilla, shaped) the prior's settings do not matter: jobs of a sweep over priors
    share such a run."""
    a, b = leaves(started), leaves(now)
    out = []
    for key in sorted(set(a) & set(b)):
        if key in _RESUMES_UNDER or key.startswith(_RESUMES_UNDER_SECTIONS):
            continue
        if key.startswith("prior.") and (not uses_prior or key.split(".", 1)[1] in _PRIOR_OPERATIONAL):
            continue
        if a[key] != b[key]:
            out.append(f"{key}: {a[key]!r} -> {b[key]!r}")
    return sorted(out, key=lambda line: not line.split(":")[0].endswith(("name", "seed")))  # names first
