"""Benchmarks: option-env primitive steps/s under random skills against the bare environment,
and the training throughput of the two learners.

MiniGrid: against bare random MiniGrid steps on the same seeded layouts. Crafter: the option env
in its pixel-free mode against stock ``crafter.Env`` random steps, which render every frame.
SkillHack: against random keystrokes in the bare MiniHack env of the same level. uArm: against
random primitive commands of the bare block-world simulator. Both sides run
in the same process and count their resets; the result is reported as a ratio.
``bench_learners``: primitive steps/s of PPO and of the IMPALA-style learner (its actor processes
included) training the same task for the same budget, one after the other, as a ratio.
"""

from __future__ import annotations

import time

import numpy as np

from llmhrl.envs import make_task
from llmhrl.skills.minigrid import minigrid_skills
from llmhrl.skills.option_env import OptionEnv


def _bare_rate(env, actions, rng, steps: int, seed: int) -> float:
    """Random primitive steps/s of a bare env over ``actions``, resets included."""
    t0 = time.perf_counter()
    env.reset(seed=seed)
    ep, n = 0, 0
    while n < steps:
        _, _, term, trunc, _ = env.step(actions[int(rng.integers(len(actions)))])
        n += 1
        if term or trunc:
            ep += 1
            env.reset(seed=seed + ep)
    return n / (time.perf_counter() - t0)


def _against_bare(task: str, actions, skills, steps: int, seed: int, bare_key: str = "bare_steps_per_s",
                  unwrap: bool = False) -> dict:
    """The option env of ``task`` under random skills of ``skills`` against random primitive
    ``actions(env)`` of the bare env (gymnasium's wrappers included unless ``unwrap``), one after
    the other from one generator."""
    rng = np.random.default_rng(seed)
    env = make_task(task).unwrapped if unwrap else make_task(task)
    bare = _bare_rate(env, actions(env), rng, steps, seed)
    o = _option_env_rate(OptionEnv(make_task(task), skills), rng, steps, seed)
    return {"task": task, bare_key: bare, "option_env_steps_per_s": o["steps_per_s"],
            "ratio": o["steps_per_s"] / bare, "option_decisions_per_s": o["decisions_per_s"]}


def bench_option_env(task: str, steps: int = 20000, seed: int = 0) -> dict:
    return _against_bare(task, lambda env: list(range(7)), minigrid_skills(), steps, seed)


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


def bench_skillhack(task: str, steps: int = 5000, seed: int = 0) -> dict:
    from llmhrl.skills.skillhack import skillhack_skills

    # random walking: NetHack's cheapest keystrokes
    return _against_bare(task, lambda env: [env.key(k) for k in b"hjklyubn"], skillhack_skills(), steps, seed,
                         "bare_minihack_steps_per_s", unwrap=True)


def bench_uarm(task: str, steps: int = 20000, seed: int = 0) -> dict:
    """The block world's option env (the uArm's hard-coded skills) against random primitive
    commands of the bare simulator."""
    from llmhrl.skills.uarm import uarm_skills

    return _against_bare(task, lambda env: list(range(env.action_space.n)), uarm_skills(), steps, seed)


def bench(task: str, steps: int = 20000, seed: int = 0) -> dict:
    """The benchmark of ``task``'s environment."""
    family = check_task(task)
    fn = {"crafter": bench_crafter, "skillhack": bench_skillhack, "uarm": bench_uarm}.get(family, bench_option_env)
    return fn(task, steps, seed)


def check_task(task: str) -> str:
    """``task``'s environment family; an unknown task is the user's error (the env's message)."""
    from llmhrl.envs import task_env
    from llmhrl.errors import UserError

    try:
        return task_env(task)
    except ValueError as e:
        raise UserError(f"{e} (--task)") from None


def bench_learners(task: str, steps: int = 20000, seed: int = 0) -> dict:
    """Training primitive steps/s of learner=ppo and learner=impala (method=vanilla, so no
    prior is involved), each from its start to ``steps`` (actor start-up included)."""
    import tempfile
    from pathlib import Path

    from hydra import compose, initialize_config_dir

    from llmhrl.envs import task_env
    from llmhrl.runner.conf import CONF_DIR
    from llmhrl.runner.train import train

    check_task(task)
    out = {"task": task, "steps": steps}
    for name in ("ppo", "impala"):
        with initialize_config_dir(CONF_DIR, version_base="1.3"):
            cfg = compose("config", overrides=[f"env={task_env(task)}", f"task={task}", "method=vanilla",
                                               f"learner={name}", f"train.env_steps={steps}",
                                               "train.progress=false", "eval.episodes=1", f"seed={seed}"])
        with tempfile.TemporaryDirectory() as d:
            result = train(cfg, Path(d))
        out[f"{name}_steps_per_s"] = result["train_env_steps"] / result["train_wall_s"]
    out["ratio_impala_over_ppo"] = out["impala_steps_per_s"] / out["ppo_steps_per_s"]
    return out
