"""Training success of runs at given primitive steps, side by side (not a test).

    python experiments/success_at_steps.py RUN_DIR [RUN_DIR ...] [--steps 50000,100000,150000]

Per run: the training-success curve that the figures draw (``llmhrl.analysis.figures.curve``),
read at each step of ``--steps`` (empty past the run's last step, so a partial run compares
with finished ones), steps to 50% and 90% training success as ``llmhrl summary`` computes them,
and the final evaluation where the run has one. Prints a markdown table.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from llmhrl.analysis.figures import curve
from llmhrl.analysis.summary import read_metrics, steps_to_success, summarize


def _k(x) -> str:
    return "-" if x is None else f"{x / 1000:.0f}k"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--steps", default="50000,100000,150000,200000,250000")
    a = ap.parse_args()
    grid = np.array([float(s) for s in a.steps.split(",")])
    print("| run | prior | " + " | ".join(_k(g) for g in grid) + " | steps to 50% | steps to 90% | eval |")
    print("|---|---|" + "---|" * (len(grid) + 3))
    for d in a.runs:
        rows, s = read_metrics(d), summarize(d)
        last = rows[-1]["env_steps"] if rows else 0
        cells = [f"{v:.2f}" if g <= last else "" for g, v in zip(grid, curve(rows, grid))]
        ev = f"{s['eval_success']:.2f}" if s["finished"] else f"not evaluated ({last:,} steps)"
        print(f"| {s['task']} {s['method']} seed {s['seed']} | {s['prior'] or 'none'} | " + " | ".join(cells)
              + f" | {_k(steps_to_success(rows, 0.5))} | {_k(steps_to_success(rows, 0.9))} | {ev} |")


if __name__ == "__main__":
    main()
