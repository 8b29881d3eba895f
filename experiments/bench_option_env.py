"""Benchmark (not a test): option env vs bare MiniGrid speed, and llmxhrl training steps/s.

    python experiments/bench_option_env.py            # all three tasks
Prints one JSON line per task; the training figure is read from a short llmxhrl run.
"""

import json
import subprocess
import sys
import tempfile
from pathlib import Path

from llmhrl.envs import TASKS, task_env
from llmhrl.runner.bench import bench_option_env

if __name__ == "__main__":
    for task in TASKS:
        if task_env(task) == "minigrid":
            print(json.dumps(bench_option_env(task, 30000)))
    with tempfile.TemporaryDirectory() as d:
        subprocess.run([sys.executable, "-m", "llmhrl.cli", "train", "task=unlock_reach",
                        "train.env_steps=30000", "eval.episodes=5", "train.progress=false",
                        f"hydra.run.dir={d}"], check=True, capture_output=True)
        rows = [json.loads(line) for line in (Path(d) / "metrics.jsonl").read_text().splitlines()]
        sps = [r["steps_per_s"] for r in rows[2:]]
        print(json.dumps({"llmxhrl_training_env_steps_per_s": sum(sps) / len(sps)}))
