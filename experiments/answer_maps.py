"""Measurement (not a test): every answer map x task, by the information measure of `llmhrl prior
inspect` along oracle trajectories on held-out seeds (500000 on: never a training or evaluation
seed), for the real LLM (prior=smollm) and, for reference, the stand-ins minilm and simulated(0.1).

    python experiments/answer_maps.py [--tasks unlock_reach key_corridor_v0 ...] [--episodes 10]
        [--seed 500000] [--out experiments/results_answer_maps.md]

The maps are applied after the cache, so the model answers each decision once (the first map)
and every other map reads the same P(yes). Writes a markdown table (nats, recall@k, Yes-set size,
top-1) and prints each row as JSON.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

MAPS = ["soft", "hard:0.5", "topk:1", "topk:3", "topk:5", "zscore:0.5", "zscore:0.75", "zscore:1", "zscore:1.5",
        "zscore:2"]
TASKS = ["unlock_reach", "key_corridor_v0", "key_corridor_v1", "make_stone_pickaxe", "battle",
         "frozen_lava_cross", "swap_blocks", "desk_cleanup"]


def env_of(task: str) -> str:
    """The env a task belongs to, as its config says (conf/task/<task>.yaml: env)."""
    import yaml

    from llmhrl.runner.conf import CONF_DIR

    return yaml.safe_load((Path(CONF_DIR) / "task" / f"{task}.yaml").read_text())["env"]


def main() -> None:
    from llmhrl.runner.prior_tools import compose_cfg, inspect

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", nargs="*", default=TASKS)
    ap.add_argument("--maps", nargs="*", default=MAPS)
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--seed", type=int, default=500_000)
    ap.add_argument("--out", type=Path, default=ROOT / "experiments" / "results_answer_maps.md")
    a = ap.parse_args()
    rows = []
    for task in a.tasks:
        base = [f"env={env_of(task)}", f"task={task}", "train.torch_threads=1"]
        priors = [("smollm", m, ["prior=smollm", f"prior.answers={m}"]) for m in a.maps]
        priors += [("minilm", "soft", ["prior=minilm"]), ("simulated(0.1)", "soft", ["prior=simulated"])]
        for prior, m, over in priors:
            t0 = time.perf_counter()
            r = inspect(compose_cfg(base + over), a.episodes, seed=a.seed)
            r.pop("table")
            row = {"task": task, "prior": prior, "answers": m, "decisions": r["decisions"], "skills": r["skills"],
                   "information_gain_nats": r["information_gain_nats"], "recall_at_1": r["recall_at_1"],
                   "recall_at_3": r["recall_at_3"], "recall_at_5": r["recall_at_5"],
                   "yes_per_decision": r["yes_per_decision"], "top1_accuracy": r["top1_accuracy"],
                   "live_calls": r["prior_live_calls"], "s": round(time.perf_counter() - t0, 1)}
            rows.append(row)
            print(json.dumps(row), flush=True)
    lines = [f"# Answer maps x task, by the information measure", "",
             f"Made by `python experiments/answer_maps.py --tasks {' '.join(a.tasks)} --episodes {a.episodes} "
             f"--seed {a.seed}`: `llmhrl prior inspect` along oracle trajectories of {a.episodes} episodes from "
             f"layout seed {a.seed}. Information: the mean log-probability `p_CS = log_softmax(F)` gives the "
             f"right skill over a uniform choice (nats, lambda = 1). minilm and simulated(0.1) are not "
             f"language models (reference rows).", "",
             "| task | prior | answers | decisions | information (nats) | recall@1 | recall@3 | recall@5 | "
             "Yes per decision | top-1 |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['task']} | {r['prior']} | `{r['answers']}` | {r['decisions']} | "
                     f"{r['information_gain_nats']:.2f} | {r['recall_at_1']:.2f} | {r['recall_at_3']:.2f} | "
                     f"{r['recall_at_5']:.2f} | {r['yes_per_decision']:.1f} | {r['top1_accuracy']:.2f} |")
    a.out.write_text("\n".join(lines) + "\n")
    print(a.out)


if __name__ == "__main__":
    main()
