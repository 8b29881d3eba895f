"""Prompt variants of a prior, measured along the oracle's trajectories on seeds 500000+ (never
training or evaluation seeds): top-1 accuracy of the prior's choice, and the precision and recall
of its "Yes", per task and variant. What the defaults of prior=smollm were chosen by.

    python experiments/prior_variants.py [episodes] [task ...]

Variants: how a skill is written (the paper's ``pick:green:key`` or a phrase, MiniGrid only) and
contextual calibration (Zhao et al. 2021) off or on.
"""

from __future__ import annotations

import json
import sys

from llmhrl.envs import task_env
from llmhrl.runner.prior_tools import compose_cfg, inspect

VARIANTS = {
    "paper": ["prior.skill_text=paper", "prior.calibrate=false"],
    "paper+calibrated": ["prior.skill_text=paper", "prior.calibrate=true"],
    "phrase": ["prior.skill_text=phrase", "prior.calibrate=false"],
    "phrase+calibrated": ["prior.skill_text=phrase", "prior.calibrate=true"],
}


def main(episodes: int, tasks: list[str], prior: str = "smollm") -> list[dict]:
    rows = []
    print("| task | variant | decisions | top-1 | Yes precision | Yes recall | Yes per decision |")
    print("|---|---|---|---|---|---|---|")
    for task in tasks:
        env = task_env(task)
        for name, overrides in VARIANTS.items():
            if "phrase" in name and env != "minigrid":
                continue
            cfg = compose_cfg([f"env={env}", f"task={task}", f"prior={prior}", "prior.cache=false", *overrides])
            r = inspect(cfg, episodes)
            r.pop("table")
            rows.append({"variant": name, **r})
            print(f"| {task} | {name} | {r['decisions']} | {r['top1_accuracy']:.3f} | {r['yes_precision']:.3f} "
                  f"| {r['yes_recall']:.3f} | {r['yes_per_decision']:.1f} |", flush=True)
    return rows


if __name__ == "__main__":
    args = sys.argv[1:]
    n = int(args[0]) if args else 10
    tasks = args[1:] or ["unlock_reach", "key_corridor_v0", "key_corridor_v1"]
    out = main(n, tasks)
    print(json.dumps(out, indent=1))
