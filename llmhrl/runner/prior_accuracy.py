"""How often a prior agrees with the task's oracle, along oracle-driven trajectories.

Two numbers: ``top1`` (the prior's highest-scoring "Yes" is the oracle's next skill) and
``question_accuracy`` (fraction of the per-skill yes/no answers that match the oracle's).
"""

from __future__ import annotations

import numpy as np
from omegaconf import OmegaConf

from llmhrl.priors.base import PriorQuery
from llmhrl.runner import build


def measure(task: str, prior: str, seeds: int = 50, prior_overrides: dict | None = None) -> dict:
    from hydra import compose, initialize_config_dir

    from llmhrl.runner.train import CONF_DIR

    with initialize_config_dir(CONF_DIR, version_base="1.3"):
        cfg = compose("config", overrides=[f"task={task}", f"prior={prior}"])
    for k, v in (prior_overrides or {}).items():
        if k in cfg.prior:
            OmegaConf.update(cfg, f"prior.{k}", v)
    env = build.option_env(cfg)
    provider = build.prior_provider(cfg)
    skills = tuple(env.library.descriptions)
    top1, qacc = [], []
    for s in range(seeds):
        env.reset(seed=500_000 + s)
        for _ in range(cfg.env.max_decisions):
            oracle = env.unwrapped.oracle_subtask()
            F = provider.answer(PriorQuery(env.goal, env.l_traj, skills,
                                           oracle if provider.needs_oracle else None))
            truth = np.array([d == oracle for d in skills])
            top1.append(bool(F.max() > 0 and skills[int(F.argmax())] == oracle))
            qacc.append(float(((F > 0.5) == truth).mean()))
            _, _, term, trunc, _ = env.step(env.library.index[oracle])
            if term or trunc:
                break
    return {"task": task, "prior": provider.name, "is_language_model": provider.is_language_model,
            "decisions": len(top1), "top1": float(np.mean(top1)),
            "question_accuracy": float(np.mean(qacc))}
