"""Requests per run, per-skill vs batched mode (a benchmark, not a test).

Trains llmxhrl on one task against the loopback chat-completions server of the test suite (a
rule-based stand-in, not a language model: the counts are what this measures) with a fresh
cache for each mode, then a second seed on the warm cache.

    python experiments/prior_calls.py [task] [env_steps]
"""

import json
import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from llmhrl.runner.prior_tools import compose_cfg  # noqa: E402
from llmhrl.runner.train import train  # noqa: E402
from tests.llm_server import FakeLLMServer  # noqa: E402

KEYS = ("prior_queries", "prior_questions", "prior_memo_hits", "prior_calls", "prior_cache_hits",
        "prior_live_calls", "prior_prompt_tokens", "prior_completion_tokens")

if __name__ == "__main__":
    task = sys.argv[1] if len(sys.argv) > 1 else "unlock_reach"
    steps = sys.argv[2] if len(sys.argv) > 2 else "20000"
    with FakeLLMServer() as server, tempfile.TemporaryDirectory() as tmp:
        for mode in ("per_skill", "batched"):
            os.environ["LLMHRL_CACHE_DIR"] = f"{tmp}/cache-{mode}"
            for seed in (0, 1):
                cfg = compose_cfg([f"task={task}", "prior=local", f"prior.api_base={server.url}",
                                   "prior.model=rule-model", f"prior.mode={mode}", f"seed={seed}",
                                   f"train.env_steps={steps}", "train.progress=false", "eval.episodes=10"])
                out = Path(tmp) / f"{mode}-{seed}"
                train(cfg, out)
                last = json.loads((out / "metrics.jsonl").read_text().splitlines()[-1])
                print(json.dumps({"task": task, "mode": mode, "seed": seed, "env_steps": last["env_steps"],
                                  **{k: last[k] for k in KEYS}}), flush=True)
