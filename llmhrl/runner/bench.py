"""Benchmark: option-env primitive steps/s under random skills vs bare random MiniGrid steps.

Both run in the same process on the same seeded layouts; the result is reported as a ratio.
"""

from __future__ import annotations

import time

import numpy as np

from llmhrl.envs import make_task
from llmhrl.skills.minigrid import minigrid_skills
from llmhrl.skills.option_env import OptionEnv


def bench_option_env(task: str, steps: int = 20000, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    env = make_task(task)
    env.reset(seed=seed)
    ep, n, t0 = 0, 0, time.perf_counter()
    while n < steps:
        _, _, term, trunc, _ = env.step(int(rng.integers(7)))
        n += 1
        if term or trunc:
            ep += 1
            env.reset(seed=seed + ep)
    bare = n / (time.perf_counter() - t0)

    oenv = OptionEnv(make_task(task), minigrid_skills())
    oenv.reset(seed=seed)
    ep, t0 = 0, time.perf_counter()
    decisions = 0
    while oenv.env_steps < steps:
        _, _, term, trunc, _ = oenv.step(int(rng.integers(oenv.n_actions)))
        decisions += 1
        if term or trunc:
            ep += 1
            oenv.reset(seed=seed + ep)
    dt = time.perf_counter() - t0
    option = oenv.env_steps / dt
    return {"task": task, "bare_steps_per_s": bare, "option_env_steps_per_s": option,
            "ratio": option / bare, "option_decisions_per_s": decisions / dt}
