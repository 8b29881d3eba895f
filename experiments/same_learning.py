"""Experiment (not a test): does a code change keep the learning? Seeds trained by a base commit
and by this checkout, side by side.

    python experiments/same_learning.py --base 1881273 --seeds 0,1,2,3,4 [OVERRIDE ...]
    python experiments/same_learning.py --compare DIR_BASE DIR_NEW      # tables from finished sweeps

Each side is one Hydra multirun over the seeds (the joblib launcher, ``hydra.launcher.n_jobs=2``),
the base side from a git worktree imported through PYTHONPATH with the same interpreter and
packages. Printed: per seed, final evaluation success and primitive steps to 90% training
success, and each side's mean and standard deviation, as a markdown table.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from llmhrl.analysis.summary import find_runs, summarize

ROOT = Path(__file__).resolve().parents[1]


def sweep(code_dir: Path, out: Path, seeds: str, overrides: list[str], n_jobs: int) -> None:
    env = dict(os.environ, PYTHONPATH=str(code_dir), WANDB_MODE="disabled")
    subprocess.run([sys.executable, "-m", "llmhrl.cli", "train", "-m", f"seed={seeds}", *overrides,
                    "train.progress=false", f"hydra.sweep.dir={out}", f"hydra.launcher.n_jobs={n_jobs}"],
                   env=env, cwd=code_dir, check=True, capture_output=True)


def table(dirs: dict[str, Path]) -> str:
    rows = {name: sorted((summarize(r) for r in find_runs(d)), key=lambda s: s["seed"]) for name, d in dirs.items()}
    names = list(dirs)
    seeds = sorted({s["seed"] for side in rows.values() for s in side})
    out = ["| seed | " + " | ".join(f"{n}: eval success | {n}: steps to 90%" for n in names) + " |",
           "|---|" + "---|---|" * len(names)]
    by = {n: {s["seed"]: s for s in rows[n]} for n in names}
    for seed in seeds:
        cells = []
        for n in names:
            s = by[n].get(seed, {})
            cells += [f"{s.get('eval_success', float('nan')):.2f}", str(s.get("steps_to_90"))]
        out.append(f"| {seed} | " + " | ".join(cells) + " |")

    def ms(vals):
        vals = [v for v in vals if v is not None]
        if not vals:
            return "n/a"
        sd = statistics.stdev(vals) if len(vals) > 1 else 0.0
        return f"{statistics.mean(vals):.3g} ± {sd:.2g} (n={len(vals)})"

    cells = []
    for n in names:
        cells += [ms([s["eval_success"] for s in rows[n]]), ms([s["steps_to_90"] for s in rows[n]])]
    out.append("| mean ± sd | " + " | ".join(cells) + " |")
    walls = {n: sum(s["wall_s"] or 0 for s in rows[n]) for n in names}
    out.append("")
    out.append("Summed run wall time (train + eval, s): " + ", ".join(f"{n} {w:.0f}" for n, w in walls.items()))
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", help="the commit to compare against")
    ap.add_argument("--seeds", default="0,1,2,3,4")
    ap.add_argument("--n-jobs", type=int, default=2)
    ap.add_argument("--out", default=None, help="keep the sweeps here (default: a temporary directory)")
    ap.add_argument("--compare", nargs=2, metavar=("DIR_BASE", "DIR_NEW"))
    ap.add_argument("overrides", nargs="*", default=["task=key_corridor_v1", "method=llmxhrl"])
    a = ap.parse_args()
    if a.compare:
        print(table({"base": Path(a.compare[0]), "new": Path(a.compare[1])}))
        return
    if not a.base:
        ap.error("--base COMMIT (or --compare DIR_BASE DIR_NEW)")
    out = Path(a.out or tempfile.mkdtemp(prefix="same_learning_"))
    out.mkdir(parents=True, exist_ok=True)
    base_dir = out / "code_base"
    if not base_dir.exists():
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base_dir), a.base],
                       check=True, capture_output=True)
    try:
        for name, code in (("base", base_dir), ("new", ROOT)):
            sweep(code, out / name, a.seeds, a.overrides, a.n_jobs)
            print(f"{name}: done", flush=True)
        print(table({f"base {a.base}": out / "base", "new": out / "new"}))
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base_dir)],
                       capture_output=True)


if __name__ == "__main__":
    main()
