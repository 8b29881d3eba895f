"""Seconds per high-level decision of prior=smollm: the fast scoring path (cached prompt prefix,
one packed pass over every skill's remainder) against full-prompt scoring (each skill's whole
prompt on its own, what prior=hf does), in the same run, on the same decisions; and the fast path
in bfloat16 against float32, with how often the two pick the same top skill.

    python experiments/bench_smollm.py [task] [decisions] [threads]

Decisions are taken along the oracle's trajectories on seeds 500000+ (never training or evaluation
seeds). Full-prompt scoring is timed on the first 2 decisions only (it takes tens of seconds each).
``make bench`` runs it on UnlockReach.
"""

from __future__ import annotations

import copy
import json
import sys
import time

import numpy as np
import torch
from hydra import compose, initialize_config_dir

from llmhrl.envs import task_env
from llmhrl.priors.base import PriorQuery
from llmhrl.priors.smollm import Scorer, load, shipped_model
from llmhrl.runner import build
from llmhrl.runner.conf import CONF_DIR


def decisions(task: str, n: int):
    with initialize_config_dir(CONF_DIR, version_base="1.3"):
        cfg = compose("config", overrides=[f"env={task_env(task)}", f"task={task}", "prior=smollm",
                                           "prior.cache=false"])
    env, provider = build.option_env(cfg), build.prior_provider(cfg)
    skills = tuple(env.library.descriptions)
    out, ep = [], 0
    while len(out) < n:
        env.reset(seed=500_000 + ep)
        ep += 1
        for _ in range(env.max_decisions):
            out.append(provider.prompt_parts(PriorQuery(env.goal, env.l_traj, skills, None,
                                                        env.state_text, env.done_skills)))
            _, _, term, trunc, _ = env.step(env.library.index[env.unwrapped.oracle_subtask()])
            if term or trunc or len(out) >= n:
                break
    return out


def timed(fn, items, warm: bool = True):
    if warm:
        fn(items[0])  # warm-up: the prefix cache, allocator, kernels
    t0 = time.perf_counter()
    res = [fn(x) for x in items]
    return (time.perf_counter() - t0) / len(items), res


def main(task: str = "unlock_reach", n: int = 20, threads: int = 2) -> dict:
    torch.set_num_threads(threads)
    parts = decisions(task, n)
    tok, m32 = load(str(shipped_model()), "float32", "cpu")
    s32 = Scorer(tok, m32)
    s16 = Scorer(tok, copy.deepcopy(m32).to(torch.bfloat16))
    full_s, full = timed(lambda p: s32.full([p[0] + p[1] + r for r in p[2]]), parts[:2], warm=False)
    f32_s, f32 = timed(lambda p: s32.fast(*p), parts)
    b16_s, b16 = timed(lambda p: s16.fast(*p), parts)
    agree = float(np.mean([np.argmax(a) == np.argmax(b) for a, b in zip(f32, b16)]))
    diff = float(max(np.abs(a - b).max() for a, b in zip(f32[:2], full)))
    result = {
        "task": task, "skills": len(parts[0][2]), "decisions": n, "threads": threads,
        "full_prompt_s_per_decision": round(full_s, 3),
        "fast_float32_s_per_decision": round(f32_s, 3),
        "fast_bfloat16_s_per_decision": round(b16_s, 3),
        "speedup_fast_float32_vs_full": round(full_s / f32_s, 1),
        "speedup_fast_bfloat16_vs_full": round(full_s / b16_s, 1),
        "bfloat16_same_top_skill_as_float32": agree,
        "max_abs_diff_fast_vs_full_float32": diff,
    }
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    args = sys.argv[1:]
    main(args[0] if args else "unlock_reach", int(args[1]) if len(args) > 1 else 20,
         int(args[2]) if len(args) > 2 else 2)
