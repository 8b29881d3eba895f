"""The training loop of the tabular learner (``learner=qlearning``), budgeted in episodes as in
the paper's robot experiment. Same run directory as the deep learners: ``metrics.jsonl`` (one
line per episode), ``checkpoint.pt`` (the table, the RNG and the prior's memo: a killed run
resumes exactly), ``eval.json`` (greedy table, lambda = 0, no prior built)."""

from __future__ import annotations

import json
import pickle
import time
from dataclasses import fields
from pathlib import Path

import numpy as np
import torch
from omegaconf import DictConfig

from llmhrl.learners.qlearning import QConfig, TabularQ
from llmhrl.learners.schedules import lambda_at
from llmhrl.priors.base import p_cs
from llmhrl.runner import build
from llmhrl.runner.evaluate import run_episodes
from llmhrl.runner.loggers import make_logger
from llmhrl.runner.progress import track
from llmhrl.runner.rundir import run_name, save_atomic, trim_metrics, write_eval


def make_learner(cfg: DictConfig, n_actions: int) -> TabularQ:
    names = {f.name for f in fields(QConfig)}
    return TabularQ(n_actions, QConfig(**{k: v for k, v in cfg.learner.items() if k in names}))


def greedy_policy(learner: TabularQ, seed: int):
    rng = np.random.default_rng(seed)
    return lambda obs, env: learner.greedy(obs, rng)


def train_tabular(cfg: DictConfig, out: Path, progress_log=None) -> dict:
    """``progress_log``: where the progress lines go besides the console (the run's train.log)."""
    env = build.option_env(cfg)
    skills = tuple(env.library.descriptions)
    learner = make_learner(cfg, env.n_actions)
    provider = build.prior_provider(cfg, preflight=False) if cfg.method.use_prior else None  # train() checked it
    episodes = int(cfg.train.episodes)
    rng = np.random.default_rng(cfg.seed)
    start, ckpt, metrics = 0, out / "checkpoint.pt", out / "metrics.jsonl"
    if cfg.train.force:
        ckpt.unlink(missing_ok=True)
    if ckpt.exists():
        state = torch.load(ckpt, weights_only=False)
        learner.load_state_dict(state["learner"])
        rng = pickle.loads(state["rng"])
        start = state["episode"]
        env.env_steps = state["env_steps"]
        if provider is not None and state["prior"] is not None:
            provider.load_state(state["prior"])
    trim_metrics(metrics, start)

    logger = make_logger(cfg, out)
    t0 = time.perf_counter()
    for ep in track(range(start, episodes), initial=start, total=episodes, unit="episode",
                    enabled=cfg.train.progress, desc=run_name(cfg), log=progress_log):
        lam = lambda_at(ep / episodes, **cfg.method.lambda_schedule) if provider else 0.0
        obs, _ = env.reset(seed=cfg.seed * 10_000 + ep)
        total, done, steps0 = 0.0, False, env.env_steps
        while not done:
            bias = None
            if provider is not None and lam > 0:
                bias = lam * p_cs(provider.answer(build.prior_query(provider, env, skills))).numpy()
            a = learner.act(obs, bias, rng)
            nxt, r, term, trunc, info = env.step(a)
            learner.update(obs, a, r, info["duration"], nxt, term)
            obs, total, done = nxt, total + r, term or trunc
        row = {"iteration": ep + 1, "episode": ep + 1, "env_steps": env.env_steps, "episodes": ep + 1,
               "train_success": float(info["success"]), "train_return": total,
               "episode_steps": env.env_steps - steps0, "lambda": lam,
               "prior": provider.name if provider else None,
               **(provider.stats.as_metrics() if provider else {"prior_queries": 0}),
               "states_seen": len(learner.q)}
        with metrics.open("a") as f:
            f.write(json.dumps(row) + "\n")
        logger.log(row)
        if (ep + 1) % int(cfg.train.checkpoint_every) == 0 or ep + 1 == episodes:
            state = {"learner": learner.state_dict(), "rng": pickle.dumps(rng), "episode": ep + 1,
                     "env_steps": env.env_steps, "prior": provider.state() if provider else None}
            save_atomic(state, ckpt)

    eval_env = build.option_env(cfg, shaped=False)
    result = run_episodes(eval_env, greedy_policy(learner, cfg.seed), cfg.eval.episodes, cfg.seed)
    result.update({"greedy": True, "lambda": 0.0, "prior_queries": 0, "prior": None,
                   "train_episodes": episodes})
    write_eval(out, cfg, result, provider, env.env_steps, t0)
    logger.log({f"eval/{k}": v for k, v in result.items() if isinstance(v, (int, float))})
    logger.finish()
    return result
