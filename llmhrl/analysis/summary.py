"""Per-run summaries: final evaluation, and primitive steps to first reach a training success rate."""

from __future__ import annotations

import json
import re
import time
from pathlib import Path


def read_metrics(run_dir: Path) -> list[dict]:
    """metrics.jsonl of a run ([] for the baselines that do not learn)."""
    path = Path(run_dir) / "metrics.jsonl"
    return [json.loads(line) for line in path.read_text().splitlines()] if path.exists() else []


def steps_to_success(rows: list[dict], threshold: float = 0.9, window: int = 3,
                     min_episodes: int = 10) -> int | None:
    """Primitive env steps at which training success, averaged over the episodes that ended in
    the last ``window`` iterations, first reaches ``threshold``; None if it never does. The
    average needs at least ``min_episodes`` episodes: where the last ``window`` iterations ended
    fewer, it reaches back over as many earlier iterations as it takes (a learner that logs one
    row per episode, as tabular Q-learning does, is averaged over its last ``min_episodes``
    episodes; early PPO iterations end few episodes, often the lucky short ones: one success out
    of one episode is not 100%). Rows without episode counts weigh one each."""
    counted = all("episodes" in r for r in rows)
    prev, succ, n = 0, [], []
    for r in rows:
        k = (r["episodes"] - prev) if counted else 1
        prev = r["episodes"] if counted else prev
        n.append(k)
        succ.append((r["train_success"] or 0.0) * k)
    for i in range(window - 1, len(rows)):
        start = i - window + 1
        total = sum(n[start : i + 1])
        while counted and total < min_episodes and start > 0:
            start -= 1
            total += n[start]
        if total == 0 or (counted and total < min_episodes):
            continue
        if sum(succ[start : i + 1]) / total >= threshold:
            return int(rows[i]["env_steps"])
    return None


def run_config(run_dir: Path) -> dict:
    """The run's resolved config.yaml as a plain dict ({} where there is none)."""
    import yaml

    path = Path(run_dir) / "config.yaml"
    # libyaml's safe loader where PyYAML has it: the same dict, about 10x faster over a sweep's configs
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    return (yaml.load(path.read_text(), Loader=loader) or {}) if path.exists() else {}


def summarize(run_dir: Path) -> dict:
    """One run's line: from its eval.json where it finished; an unfinished run (training, or
    stopped before its evaluation) is named from its config.yaml, with its budget, so a sweep's
    table shows how far each job got."""
    run_dir = Path(run_dir)
    rows = read_metrics(run_dir)
    ev = json.loads((run_dir / "eval.json").read_text()) if (run_dir / "eval.json").exists() else {}
    cfg = run_config(run_dir)
    return {
        "run": str(run_dir), "task": ev.get("task", (cfg.get("task") or {}).get("name")),
        "method": ev.get("method", (cfg.get("method") or {}).get("name")),
        "seed": ev.get("seed", cfg.get("seed")), "prior": rows[0].get("prior") if rows else ev.get("prior"),
        "eval_success": ev.get("success_rate"), "train_env_steps": rows[-1]["env_steps"] if rows else 0,
        "steps_to_90": steps_to_success(rows, 0.9), "wall_s": ev.get("train_wall_s"),
        "finished": bool(ev), "budget": (cfg.get("train") or {}).get("env_steps"),
        "training_now": None if ev else training_now(run_dir),
        "last_row_age_s": None if ev or not rows else time.time() - (run_dir / "metrics.jsonl").stat().st_mtime,
    }


def training_now(run_dir: Path) -> bool:
    """Whether a process holds the run directory's lock (``train`` holds it while it works there)."""
    import fcntl

    lock = Path(run_dir) / ".lock"
    if not lock.exists():
        return False
    with lock.open("a") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return True
        fcntl.flock(f, fcntl.LOCK_UN)
        return False


def find_runs(root: Path) -> list[Path]:
    """Run directories under ``root``: those with metrics (training) or an eval.json, in a sweep's
    job order (``2_...`` before ``10_...``: numbers in the names compare as numbers)."""
    root = Path(root)
    found = {p.parent for p in root.rglob("metrics.jsonl")} | {p.parent for p in root.rglob("eval.json")}
    return sorted(found, key=natural_key)


def natural_key(path: Path | str) -> tuple:
    """Sort key of a path whose parts' digit runs compare as numbers: ``seed2`` < ``seed10``."""
    return tuple(tuple((0, int(t), "") if t.isdigit() else (1, 0, t) for t in re.split(r"(\d+)", part))
                 for part in Path(path).parts)


def progress(r: dict) -> str:
    """How far an unfinished run got, from its :func:`summarize` line, and whether a process is
    training it now or it stopped (the same command resumes it)."""
    from llmhrl.timefmt import duration

    state = "training now" if r["training_now"] else "stopped"
    if r["last_row_age_s"] is not None:
        state += f", last iteration {duration(r['last_row_age_s'])} ago"
    steps = f"{r['train_env_steps']:,} of {r['budget']:,} steps; " if r["budget"] else ""
    return f"not evaluated ({steps}{state})"

