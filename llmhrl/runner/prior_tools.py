"""``llmhrl prior ...``: warm the cache, export / import answers, inspect a prior's quality.

Every command takes the same Hydra overrides as ``llmhrl train`` (``task=... prior=...
prior.model=...``), so it asks exactly the questions training would ask.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig

from llmhrl.priors.base import PriorQuery, p_cs
from llmhrl.runner import build, parts
from llmhrl.runner.progress import track
from llmhrl.skills.option_env import format_traj
from llmhrl.runner.conf import CONF_DIR


def compose_cfg(overrides: Sequence[str]) -> DictConfig:
    with initialize_config_dir(CONF_DIR, version_base="1.3"):
        return compose("config", overrides=list(overrides))


# -- warm ------------------------------------------------------------------------------
def relevant_skills(goal: str, skills: Sequence[str]) -> list[str]:
    """Skills about an object whose color the goal names, plus skills without an object."""
    words = set(goal.replace(",", " ").split())
    return [s for s in skills if len(s.split(":")) < 3 or s.split(":")[1] in words]


def contexts(cfg: DictConfig, scope: str = "all", max_goals: int | None = None
             ) -> tuple[list[str], list[PriorQuery]]:
    """(skills, the decision of every (goal, l_traj) pair as training asks it): each goal of the
    task with each trajectory of up to two skills, over the whole library (``scope=all``) or over
    the goal's skills (``scope=relevant``). ``done`` names the trajectory's skills, from which a
    local model's prompt writes them in its own words (phrases on MiniGrid)."""
    if scope not in ("all", "relevant"):
        raise ValueError(f"--scope must be all or relevant, got {scope!r}")
    env = build.option_env(cfg)
    if hasattr(env.unwrapped, "caption"):
        raise ValueError(
            f"env={cfg.env.name} asks about a caption of the state too (Observation: ...), which "
            f"cannot be enumerated ahead of training; train once with the cache on (every answer "
            f"is cached), then `llmhrl prior export` to share the answers")
    skills = list(env.library.descriptions)
    skills_t = tuple(skills)
    goals = type(env.unwrapped).goal_texts()[: max_goals or None]
    out = []
    for goal in goals:
        pool = skills if scope == "all" else relevant_skills(goal, skills)
        trajs = ((), *((a,) for a in pool), *((a, b) for a in pool for b in pool))
        out += [PriorQuery(goal, format_traj(t), skills_t, done=t) for t in trajs]
    return skills, out


def plan(cfg: DictConfig, scope: str = "all", max_goals: int | None = None,
         count_cached: bool = True) -> dict:
    """How many requests, tokens and dollars warming would take (nothing is sent)."""
    provider = build.prior_provider(cfg, preflight=False)
    local = hasattr(provider, "answered")  # a local model (smollm): one scoring pass per decision
    if not local and not hasattr(provider, "request"):
        raise ValueError(f"prior={cfg.prior.name} has no cache to warm (it answers as fast as training "
                         f"asks); warm a language-model prior (smollm, openai, litellm, local)")
    skills, ctx = contexts(cfg, scope, max_goals)
    if local:
        done = sum(provider.answered(q) for q in ctx) if count_cached and len(ctx) <= 200_000 else None
        return {"prior": provider.name, "mode": "local model", "scope": scope, "contexts": len(ctx),
                "requests": len(ctx), "already_cached": done, "to_send": len(ctx) - (done or 0),
                "prompt_tokens_est": None, "completion_tokens_est": None, "cost_usd_est": 0.0,
                "provider": provider}
    per_ctx = 1 if provider.mode == "batched" else len(skills)
    total = len(ctx) * per_ctx
    sample = provider.requests(ctx[0].goal, ctx[0].traj, skills)[0][0]
    prompt_tokens = int(len(sample) / 4)  # about 4 characters per token
    completion_tokens = 2 * len(skills) if provider.mode == "batched" else 1
    cached = None
    if count_cached and provider.cache is not None and total <= 200_000:
        cached = sum(provider.key(prompt, params) in provider.cache
                     for q in ctx for prompt, params in provider.requests(q.goal, q.traj, skills))
    todo = total - (cached or 0)
    # a server of one's own (prior=local) costs nothing per token: litellm's map would price it
    # as OpenAI's model of the same name (its requests go to openai/<model>), or not at all, and
    # importing litellm to look it up takes 4-5 s
    price = None if cfg.prior.name == "local" else _price(cfg, prompt_tokens * todo, completion_tokens * todo)
    return {"prior": provider.name, "mode": provider.mode, "scope": scope,
            "contexts": len(ctx), "requests": total, "already_cached": cached,
            "to_send": todo, "prompt_tokens_est": prompt_tokens * todo,
            "completion_tokens_est": completion_tokens * todo,
            "cost_usd_est": price, "provider": provider}


def _price(cfg: DictConfig, prompt_tokens: int, completion_tokens: int) -> float | None:
    """Dollars for these tokens by litellm's price map; None where it has no price."""
    try:
        from llmhrl.priors.llm import _litellm

        p_cost, c_cost = _litellm().cost_per_token(model=parts._litellm_model(cfg), prompt_tokens=prompt_tokens,
                                                   completion_tokens=completion_tokens)
        return float(p_cost + c_cost)
    except Exception:
        return None


def warm(cfg: DictConfig, scope: str = "all", max_goals: int | None = None,
         progress: bool = True) -> dict:
    """Ask every question of every (goal, l_traj) once; answers land in the shared cache."""
    provider = build.prior_provider(cfg)
    skills, ctx = contexts(cfg, scope, max_goals)
    for query in track(ctx, total=len(ctx), desc=f"warm {provider.name}", unit="context",
                       enabled=progress):
        provider.answer(query)
    return {"prior": provider.name, "contexts": len(ctx), **provider.stats.as_metrics()}


# -- inspect ---------------------------------------------------------------------------
RECALL_AT = (1, 3, 5)


def recall_at(F: np.ndarray, truth: np.ndarray, k: int) -> float:
    """Whether the right skill is among the prior's ``k`` highest answers, ties broken at random
    (its expected value: a tie across the cut counts the share of the tie that falls inside)."""
    f = float(F[truth].max())
    above = int((F > f + 1e-9).sum())
    tied = int((np.abs(F - f) <= 1e-9).sum())
    return float(np.clip((k - above) / tied, 0.0, 1.0))


def information_gain(F: np.ndarray, truth: np.ndarray) -> float:
    """How much the prior tells the policy of the right skill, in nats: ``p_CS(right) - log(1/K)``
    with ``p_CS = log_softmax(F)`` at lambda = 1, over ``K`` skills. 0: no more than a uniform
    choice; a Yes to the right skill alone and No to the ``K - 1`` others gives
    ``1 + log K - log(e + K - 1)`` (0.97 nats at K = 55)."""
    return float(p_cs(F).numpy()[truth].max() + np.log(len(F)))


def inspect(cfg: DictConfig, episodes: int = 20, seed: int = 500_000) -> dict:
    """Score the prior along oracle trajectories of ``episodes`` layouts from ``seed`` on: for
    each decision, the log-probability its ``p_CS`` adds to the right next skill over uniform
    (nats, lambda = 1), whether the right skill is its choice (top-1) or among its k best
    (recall@k), and the precision, recall and size of its Yes set (F > 0.5). Returns the
    metrics and the table of the first episode."""
    env = build.option_env(cfg)
    provider = build.prior_provider(cfg)
    skills = tuple(env.library.descriptions)
    top1, only, tp, fp, fn, n_yes, rows = [], [], 0, 0, 0, [], []
    gain, recall = [], {k: [] for k in RECALL_AT}
    for ep in range(episodes):
        env.reset(seed=seed + ep)
        for _ in range(env.max_decisions):
            oracle = env.unwrapped.oracle_subtask()
            F = provider.answer(build.prior_query(provider, env, skills))
            truth = np.array([s == oracle for s in skills])
            best = np.flatnonzero(F >= F.max() - 1e-9)
            top1.append(float(truth[best].sum() / len(best)))  # greedy choice, ties split evenly
            gain.append(information_gain(F, truth))
            for k in RECALL_AT:
                recall[k].append(recall_at(F, truth, k))
            yes = F > 0.5
            only.append(bool(yes[truth].any() and yes.sum() == 1))
            tp += int((yes & truth).sum())
            fp += int((yes & ~truth).sum())
            fn += int((~yes & truth).sum())
            n_yes.append(int(yes.sum()))
            if ep == 0:
                rows.append({"goal": env.goal, "so_far": env.l_traj, "state": env.state_text,
                             "oracle": oracle,
                             "yes": [s for s, y in zip(skills, yes) if y],
                             "F_oracle": float(F[truth].max())})
            _, _, term, trunc, _ = env.step(env.library.index[oracle])
            if term or trunc:
                break
    return {
        "task": cfg.task.name, "prior": provider.name,
        "is_language_model": provider.is_language_model, "seed": seed, "episodes": episodes,
        "decisions": len(top1), "skills": len(skills),
        "information_gain_nats": float(np.mean(gain)),
        **{f"recall_at_{k}": float(np.mean(v)) for k, v in recall.items()},
        "top1_accuracy": float(np.mean(top1)), "only_oracle_yes": float(np.mean(only)),
        "yes_precision": tp / (tp + fp) if tp + fp else 0.0,
        "yes_recall": tp / (tp + fn) if tp + fn else 0.0,
        "yes_per_decision": float(np.mean(n_yes)),
        "table": rows, **provider.stats.as_metrics(),
    }
