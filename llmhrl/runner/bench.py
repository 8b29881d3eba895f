"""Benchmarks: option-env primitive steps/s under random skills against the bare environment.

MiniGrid: against bare random MiniGrid steps on the same seeded layouts. Crafter: the option env
in its pixel-free mode against stock ``crafter.Env`` random steps, which render every frame.
Both sides run in the same process and count their resets; the result is reported as a ratio.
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

    option = _option_env_rate(OptionEnv(make_task(task), minigrid_skills()), rng, steps, seed)
    return {"task": task, "bare_steps_per_s": bare, "option_env_steps_per_s": option["steps_per_s"],
            "ratio": option["steps_per_s"] / bare, "option_decisions_per_s": option["decisions_per_s"]}


def _option_env_rate(oenv: OptionEnv, rng, steps: int, seed: int) -> dict:
    """Primitive steps/s of ``oenv`` under uniformly random skills, resets included (and timed)."""
    t0 = time.perf_counter()
    oenv.reset(seed=seed)
    resets, reset_s, decisions = 1, time.perf_counter() - t0, 0
    while oenv.env_steps < steps:
        _, _, term, trunc, _ = oenv.step(int(rng.integers(oenv.n_actions)))
        decisions += 1
        if term or trunc:
            t1 = time.perf_counter()
            oenv.reset(seed=seed + resets)
            resets, reset_s = resets + 1, reset_s + time.perf_counter() - t1
    dt = time.perf_counter() - t0
    return {"steps_per_s": oenv.env_steps / dt, "decisions_per_s": decisions / dt,
            "episodes": resets, "reset_s": reset_s, "wall_s": dt, "steps": oenv.env_steps}


def bench_crafter(task: str, steps: int = 20000, seed: int = 0) -> dict:
    import crafter

    from llmhrl.skills.crafter import crafter_skills

    rng = np.random.default_rng(seed)
    stock = crafter.Env(seed=seed)
    t0 = time.perf_counter()
    stock.reset()
    resets, reset_s, n = 1, time.perf_counter() - t0, 0
    while n < steps:
        _, _, done, _ = stock.step(int(rng.integers(len(crafter.constants.actions))))
        n += 1
        if done:
            t1 = time.perf_counter()
            stock.reset()
            resets, reset_s = resets + 1, reset_s + time.perf_counter() - t1
    stock_dt = time.perf_counter() - t0
    stock_resets, stock_reset_s = resets, reset_s

    o = _option_env_rate(OptionEnv(make_task(task), crafter_skills()), rng, steps, seed)
    stock_sps = n / stock_dt
    return {
        "task": task, "stock_crafter_steps_per_s": stock_sps, "option_env_steps_per_s": o["steps_per_s"],
        "ratio": o["steps_per_s"] / stock_sps,
        "stock_episodes": stock_resets, "stock_reset_s_each": stock_reset_s / stock_resets,
        "option_episodes": o["episodes"], "option_reset_s_each": o["reset_s"] / o["episodes"],
        "ratio_without_resets": (o["steps"] / (o["wall_s"] - o["reset_s"]))
                                / (n / (stock_dt - stock_reset_s)),
        "option_decisions_per_s": o["decisions_per_s"],
    }


def bench(task: str, steps: int = 20000, seed: int = 0) -> dict:
    """The benchmark of ``task``'s environment."""
    from llmhrl.envs import task_env

    return (bench_crafter if task_env(task) == "crafter" else bench_option_env)(task, steps, seed)
