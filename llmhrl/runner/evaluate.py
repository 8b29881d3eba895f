"""Evaluation with lambda = 0: the deployed agent, which builds and queries no prior."""

from __future__ import annotations

import numpy as np
import torch

EVAL_SEED_BASE = 1_000_000  # evaluation layouts never overlap training layouts


def evaluate(env, learner, episodes: int, greedy: bool = True, seed: int = 0) -> dict:
    successes, returns, decisions = [], [], []
    steps0 = env.env_steps
    gen = torch.Generator().manual_seed(seed)
    for ep in range(episodes):
        obs, _ = env.reset(seed=EVAL_SEED_BASE + seed * 10_000 + ep)
        total, done = 0.0, False
        while not done:
            td = learner.obs_td([obs])
            td["prior_bias"] = torch.zeros(1, env.n_actions)
            if greedy:
                learner.act(td, greedy=True)
            else:
                logits = learner.logits(td)
                td["action"] = torch.multinomial(torch.softmax(logits, -1), 1, generator=gen)[:, 0]
            obs, r, term, trunc, info = env.step(int(td["action"][0]))
            total += r
            done = term or trunc
        successes.append(info["success"])
        returns.append(total)
        decisions.append(env.decisions)
    return {
        "success_rate": float(np.mean(successes)),
        "mean_return": float(np.mean(returns)),
        "mean_decisions": float(np.mean(decisions)),
        "episodes": episodes,
        "env_steps": int(env.env_steps - steps0),
        "greedy": greedy,
        "lambda": 0.0,
        "prior_queries": 0,
        "prior": None,
    }
