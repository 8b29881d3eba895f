"""Evaluation on fresh seeded layouts.

The learned agent is evaluated with lambda = 0 and builds no prior (the paper's deployment).
The fixed baselines are evaluated the same way: ``oracle`` asks the task's state machine,
``saycan`` asks the prior at every decision (it needs the LLM at deployment).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable

import numpy as np
import torch

from llmhrl.runner import build

EVAL_SEED_BASE = 1_000_000  # evaluation layouts never overlap training layouts
SKILLS_LISTED = 5  # eval.json's skills_chosen: the agent's most chosen skills

Policy = Callable[[dict, object], int]  # (observation, option env) -> skill index


def run_episodes(env, policy: Policy, episodes: int, seed: int = 0) -> dict:
    """One episode after another on ``env`` (the fixed baselines: oracle, saycan)."""
    records, chosen = [], Counter()
    steps0 = env.env_steps
    for ep in range(episodes):
        obs, _ = env.reset(seed=episode_seed(seed, ep))
        total, done = 0.0, False
        while not done:
            a = policy(obs, env)
            chosen[a] += 1
            obs, r, term, trunc, info = env.step(a)
            total += r
            done = term or trunc
        records.append(_record(env, info, total))
    return _summarize(records, type(env.unwrapped), env.env_steps - steps0, chosen, env.library.descriptions)


def episode_seed(seed: int, ep: int) -> int:
    return EVAL_SEED_BASE + seed * 10_000 + ep


def _record(env, info: dict, total: float) -> tuple:
    task = env.unwrapped
    summary = task.episode_summary() if hasattr(task, "episode_summary") else None
    return info["success"], total, env.decisions, summary


def _summarize(records: list[tuple], task_cls, env_steps: int, chosen: Counter, names) -> dict:
    successes, returns, decisions, summaries = zip(*records)
    total = sum(chosen.values()) or 1
    result = {
        "success_rate": float(np.mean(successes)),
        "mean_return": float(np.mean(returns)),
        "mean_decisions": float(np.mean(decisions)),
        "episodes": len(records),
        "env_steps": int(env_steps),
        # what the agent does: the skills it chose most, as shares of its decisions (a seed that
        # fails often repeats one skill)
        "skills_chosen": {names[a]: round(n / total, 3) for a, n in
                          sorted(chosen.items(), key=lambda kv: (-kv[1], kv[0]))[:SKILLS_LISTED]},
    }
    if summaries[0] is not None:  # the environment's own benchmark metrics (Crafter's achievement score)
        result.update(task_cls.summarize(list(summaries)))
    return result


def evaluate(envs, learner, episodes: int, greedy: bool = True, seed: int = 0) -> dict:
    """The learned agent on ``episodes`` fresh layouts, lambda = 0, no prior.

    The episodes run side by side on ``envs`` (a list of option envs; one env runs them one
    after another), one batched forward per step for every running episode. Episode ``k`` has
    its layout seed and, when sampling, its own generator, both from ``(seed, k)``: its actions
    and result do not depend on how many run at once."""
    n_actions = envs[0].n_actions
    steps0 = sum(e.env_steps for e in envs)
    records: list[tuple | None] = [None] * episodes
    chosen: Counter = Counter()
    running: dict[int, list] = {}  # env index -> [episode, observation, return, generator]
    next_ep = 0

    def start(i: int) -> None:
        nonlocal next_ep
        obs, _ = envs[i].reset(seed=episode_seed(seed, next_ep))
        gen = None if greedy else torch.Generator().manual_seed(episode_seed(seed, next_ep))
        running[i] = [next_ep, obs, 0.0, gen]
        next_ep += 1

    for i in range(min(len(envs), episodes)):
        start(i)
    while running:
        idx = sorted(running)
        td = learner.obs_td([running[i][1] for i in idx])
        td["prior_bias"] = torch.zeros(len(idx), n_actions, device=learner.device)  # lambda = 0: no prior
        if greedy:
            actions = learner.act(td, greedy=True)["action"].tolist()
        else:
            probs = torch.softmax(learner.logits(td), -1).cpu()  # the generators are on the CPU
            actions = [int(torch.multinomial(probs[j], 1, generator=running[i][3])[0])
                       for j, i in enumerate(idx)]
        for i, a in zip(idx, actions):
            chosen[a] += 1
            obs, r, term, trunc, info = envs[i].step(a)
            state = running[i]
            state[1] = obs
            state[2] += r
            if term or trunc:
                records[state[0]] = _record(envs[i], info, state[2])
                del running[i]
                if next_ep < episodes:
                    start(i)
    result = _summarize(records, type(envs[0].unwrapped), sum(e.env_steps for e in envs) - steps0,
                        chosen, envs[0].library.descriptions)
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
        # it asks the prior at deployment: how its answers came (model, cache, shipped) is its cost
        result.update({**provider.stats.as_metrics(), "prior": provider.name,
                       "prior_is_language_model": provider.is_language_model})
    else:
        raise ValueError(f"unknown fixed policy {method!r}")
    result.update({"greedy": True, "lambda": 1.0 if method == "saycan" else 0.0})
    return result
