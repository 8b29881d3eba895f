"""Evaluate a saved run: rebuild its env and learner from config.yaml, load checkpoint.pt."""

from __future__ import annotations

import json
from pathlib import Path

from omegaconf import OmegaConf


def evaluate_run(run_dir: Path, episodes: int | None = None, greedy: bool | None = None,
                 seed: int | None = None, write: bool = False) -> dict:
    """The run's checkpoint evaluated with lambda = 0. A setting left None is the run's own (its
    ``eval.episodes``, ``eval.greedy`` and ``seed``, as its final evaluation used them), so the
    defaults reproduce its ``eval.json``."""
    run_dir = Path(run_dir)
    cfg_path, ckpt_path = run_dir / "config.yaml", run_dir / "checkpoint.pt"
    for p in (cfg_path, ckpt_path):
        if not p.exists():
            raise FileNotFoundError(f"{p} not found: is {run_dir} a finished llmhrl run directory?"
                                    + _runs_below(run_dir))
    import torch  # after the checks: a wrong directory is its error at once, not after torch loads

    from llmhrl.runner import build
    from llmhrl.runner.evaluate import evaluate

    cfg = OmegaConf.load(cfg_path)
    episodes = int(cfg.eval.episodes if episodes is None else episodes)
    greedy = bool(cfg.eval.get("greedy", False) if greedy is None else greedy)
    seed = int(cfg.seed if seed is None else seed)
    cfg.eval.episodes = episodes
    envs = build.eval_envs(cfg)  # the task's own reward, as training's evaluation scores it
    learner = build.learner(cfg, envs[0])
    learner.load_state_dict(torch.load(ckpt_path, weights_only=False, map_location="cpu")["learner"])
    result = evaluate(envs, learner, episodes, greedy, seed)
    result.update({"task": cfg.task.name, "method": cfg.method.name, "seed": int(cfg.seed),
                   "eval_seed": seed, "greedy": greedy})
    if write:  # keep what training recorded (train_prior, wall time), replace the evaluation
        path = run_dir / "eval.json"
        old = json.loads(path.read_text()) if path.exists() else {}
        path.write_text(json.dumps({**old, **result}, indent=2))
    return result


def _runs_below(root: Path, show: int = 3) -> str:
    """`` It holds N runs: a, b, ...`` where ``root`` is a directory above run directories (a
    sweep's, or ``runs/<task>``), so the error names what to evaluate instead."""
    from llmhrl.analysis.summary import find_runs

    found = [r for r in find_runs(root) if (r / "checkpoint.pt").exists()] if root.is_dir() else []
    if not found:
        return ""
    more = f", ... ({len(found) - show} more)" if len(found) > show else ""
    runs = "1 run" if len(found) == 1 else f"{len(found)} runs"
    return f" It holds {runs} below it: {', '.join(map(str, found[:show]))}{more}"
