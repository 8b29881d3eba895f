"""Benchmark (not a test): whole-run training throughput of this checkout against a base commit.

    python experiments/bench_throughput.py --base 1881273 [--steps 1200000] [--reps 1] [--side-by-side]
        [--new-override KEY=VALUE ...] [OVERRIDE ...]

The base commit is checked out as a git worktree (in a temporary directory) and imported through
PYTHONPATH with the same interpreter and packages, so the two differ only in llmhrl's code. Each
repetition trains the same run (default: ``task=key_corridor_v1 method=llmxhrl seed=0``, its
default budget) with the base code, then with this checkout's, one after the other on an
otherwise idle machine. Reported per side: process wall time (imports, building, training,
evaluation), training-loop primitive steps/s (the budget over the loop's own time, from
``metrics.jsonl``), the loop's seconds per iteration (an iteration is 512 decisions, and the
update costs the same for each: two runs' trajectories decide how many iterations a budget of
primitive steps holds), evaluation success; and the ratios new / base. ``--side-by-side`` runs the two sides at the same
time instead, one torch thread each, as a two-job sweep runs on a 2-core machine (the
machine's speed that hour is then the same for both). The prior's answers come
from the shared disk cache on both sides after the first run, so run once to warm it
(``--warm``) before timing. ``--new-override`` adds a setting to this checkout's side only (one
the base code does not have): ``--new-override learner.discount=decision`` times the per-decision
discount against the base's SMDP discount in the same run.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def start(code_dir: Path, out: Path, steps: int | None, overrides: list[str]) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(code_dir), WANDB_MODE="disabled")
    args = [sys.executable, "-m", "llmhrl.cli", "train", *overrides, "train.progress=false",
            f"hydra.run.dir={out}", "train.force=true"]
    if steps is not None:
        args.append(f"train.env_steps={steps}")
    return subprocess.Popen(args, env=env, cwd=code_dir, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)


def finish(proc: subprocess.Popen, t0: float, out: Path) -> dict:
    _, err = proc.communicate()
    wall = time.perf_counter() - t0
    if proc.returncode:
        raise SystemExit(f"training failed ({out}):\n{err[-3000:]}")
    rows = [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]
    loop_s = sum((r["env_steps"] - p) / r["steps_per_s"] for r, p in
                 zip(rows, [0] + [r["env_steps"] for r in rows[:-1]]))
    ev = json.loads((out / "eval.json").read_text())
    return {"wall_s": round(wall, 1), "env_steps": rows[-1]["env_steps"],
            # the update's cost is per iteration (512 decisions), not per primitive step, and two
            # runs' trajectories decide how many decisions their budget holds
            "iterations": rows[-1]["iteration"], "hl_steps": rows[-1]["hl_steps"],
            "loop_s_per_iteration": round(loop_s / rows[-1]["iteration"], 4),
            "loop_steps_per_s": round(rows[-1]["env_steps"] / loop_s, 1),
            "whole_run_steps_per_s": round(rows[-1]["env_steps"] / wall, 1),
            "eval_success": ev["success_rate"], "train_success_last": rows[-1]["train_success"]}


def run(code_dir: Path, out: Path, steps: int | None, overrides: list[str]) -> dict:
    t0 = time.perf_counter()
    return finish(start(code_dir, out, steps, overrides), t0, out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, help="the commit to compare against")
    ap.add_argument("--steps", type=int, default=None, help="budget (default: the task's)")
    ap.add_argument("--reps", type=int, default=1)
    ap.add_argument("--warm", action="store_true", help="one untimed run first (fills the prior cache)")
    ap.add_argument("--side-by-side", action="store_true",
                    help="run the two sides at the same time, one torch thread each (as a two-job "
                         "sweep runs its jobs on two cores), instead of one after the other")
    ap.add_argument("--new-override", action="append", default=[], metavar="KEY=VALUE",
                    help="a setting of this checkout's side only (repeatable)")
    ap.add_argument("overrides", nargs="*", default=["task=key_corridor_v1", "method=llmxhrl", "seed=0"])
    a = ap.parse_args()
    if a.side_by_side:
        a.overrides = [*a.overrides, "train.torch_threads=1"]
    with tempfile.TemporaryDirectory() as tmp:
        base_dir = Path(tmp) / "base"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base_dir), a.base],
                       check=True, capture_output=True)
        try:
            sides = {"base": base_dir, "new": ROOT}
            side_overrides = {"base": a.overrides, "new": [*a.overrides, *a.new_override]}
            if a.warm:
                run(ROOT, Path(tmp) / "warm", a.steps, a.overrides)
            results: dict[str, list[dict]] = {"base": [], "new": []}
            for rep in range(a.reps):
                if a.side_by_side:
                    t0 = time.perf_counter()
                    procs = {name: start(code, Path(tmp) / f"{name}{rep}", a.steps, side_overrides[name])
                             for name, code in sides.items()}
                    # each side's wall time ends when its own process does
                    with ThreadPoolExecutor(len(procs)) as pool:
                        futures = {name: pool.submit(finish, p, t0, Path(tmp) / f"{name}{rep}")
                                   for name, p in procs.items()}
                        done = {name: f.result() for name, f in futures.items()}
                else:
                    done = {name: run(code, Path(tmp) / f"{name}{rep}", a.steps, side_overrides[name])
                            for name, code in sides.items()}
                for name, r in done.items():
                    results[name].append(r)
                    print(json.dumps({"side": name, "rep": rep, **r}), flush=True)
            mean = lambda side, k: sum(r[k] for r in results[side]) / len(results[side])  # noqa: E731
            print(json.dumps({
                "base": a.base, "overrides": a.overrides, "new_overrides": a.new_override, "steps": a.steps or "task default",
                "side_by_side": a.side_by_side,
                "ratio_whole_run_steps_per_s": round(mean("new", "whole_run_steps_per_s")
                                                     / mean("base", "whole_run_steps_per_s"), 2),
                "ratio_loop_steps_per_s": round(mean("new", "loop_steps_per_s")
                                                / mean("base", "loop_steps_per_s"), 2),
                "ratio_wall": round(mean("base", "wall_s") / mean("new", "wall_s"), 2),
                "ratio_loop_iterations_per_s": round(mean("base", "loop_s_per_iteration")
                                                     / mean("new", "loop_s_per_iteration"), 2),
            }))
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base_dir)],
                           capture_output=True)


if __name__ == "__main__":
    main()
