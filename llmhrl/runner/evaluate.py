"""Evaluation on fresh seeded layouts.

The learned agent is evaluated with lambda = 0 and builds no prior (the paper's deployment).
The fixed baselines are evaluated the same way: ``oracle`` asks the task's state machine,
``saycan`` asks the prior at every decision (it needs the LLM at deployment).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch

from llmhrl.runner import build

EVAL_SEED_BASE = 1_000_000  # evaluation layouts never overlap training layouts

Policy = Callable[[dict, object], int]  # (observation, option env) -> skill index


def run_episodes(env, policy: Policy, episodes: int, seed: int = 0) -> dict:
    successes, returns, decisions, summaries = [], [], [], []
    steps0 = env.env_steps
    task = env.unwrapped
    for ep in range(episodes):
        obs, _ = env.reset(seed=EVAL_SEED_BASE + seed * 10_000 + ep)
        total, done = 0.0, False
        while not done:
            obs, r, term, trunc, info = env.step(policy(obs, env))
            total += r
            done = term or trunc
        successes.append(info["success"])
        returns.append(total)
        decisions.append(env.decisions)
        if hasattr(task, "episode_summary"):  # e.g. Crafter's achievements of the episode
            summaries.append(task.episode_summary())
    result = {
        "success_rate": float(np.mean(successes)),
        "mean_return": float(np.mean(returns)),
        "mean_decisions": float(np.mean(decisions)),
        "episodes": episodes,
        "env_steps": int(env.env_steps - steps0),
    }
    if summaries:  # the environment's own benchmark metrics (Crafter's achievement score)
        result.update(type(task).summarize(summaries))
    return result


def learned_policy(learner, greedy: bool, seed: int) -> Policy:
    gen = torch.Generator().manual_seed(seed)

    def policy(obs, env):
        td = learner.obs_td([obs])
        td["prior_bias"] = torch.zeros(1, env.n_actions)  # lambda = 0: no prior at deployment
        if greedy:
            return int(learner.act(td, greedy=True)["action"][0])
        probs = torch.softmax(learner.logits(td), -1)
        return int(torch.multinomial(probs, 1, generator=gen)[0, 0])

    return policy


def evaluate(env, learner, episodes: int, greedy: bool = True, seed: int = 0) -> dict:
    result = run_episodes(env, learned_policy(learner, greedy, seed), episodes, seed)
    result.update({"greedy": greedy, "lambda": 0.0, "prior_queries": 0, "prior": None})
    return result


def oracle_policy(obs, env) -> int:
    """The task's state machine: the right next sub-task, always."""
    return env.library.index[env.unwrapped.oracle_subtask()]


def saycan_policy(provider, seed: int) -> Policy:
    """SayCan without affordances: the skill with the highest prior answer, ties at random."""
    rng = np.random.default_rng(seed)

    def policy(obs, env):
        F = provider.answer(build.prior_query(provider, env, tuple(env.library.descriptions)))
        best = np.flatnonzero(F >= F.max() - 1e-9)
        return int(rng.choice(best))

    return policy


def evaluate_fixed(env, method: str, episodes: int, seed: int = 0, provider=None) -> dict:
    """Evaluate a non-learning baseline (``oracle`` or ``saycan``)."""
    if method == "oracle":
        result = run_episodes(env, oracle_policy, episodes, seed)
        result.update({"prior_queries": 0, "prior": None})
    elif method == "saycan":
        result = run_episodes(env, saycan_policy(provider, seed), episodes, seed)
        result.update({"prior_queries": provider.stats.queries, "prior": provider.name,
                       "prior_is_language_model": provider.is_language_model})
    else:
        raise ValueError(f"unknown fixed policy {method!r}")
    result.update({"greedy": True, "lambda": 1.0 if method == "saycan" else 0.0})
    return result
