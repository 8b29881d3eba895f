"""How often a prior agrees with the task's oracle, along oracle-driven trajectories.

``oracle_yes``: fraction of decisions where the oracle's next skill got a "Yes";
``only_oracle_yes``: ... and it was the only "Yes" (the prior picked exactly the right skill);
``yes_per_decision``: mean number of "Yes" answers; ``question_accuracy``: fraction of the
per-skill yes/no answers that match the oracle's.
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
    hit, only, n_yes, qacc = [], [], [], []
    for s in range(seeds):
        env.reset(seed=500_000 + s)
        for _ in range(cfg.env.max_decisions):
            oracle = env.unwrapped.oracle_subtask()
            F = provider.answer(PriorQuery(env.goal, env.l_traj, skills,
                                           oracle if provider.needs_oracle else None))
            truth = np.array([d == oracle for d in skills])
            yes = F > 0.5
            hit.append(bool(yes[truth].any()))
            only.append(bool(yes[truth].any() and yes.sum() == 1))
            n_yes.append(int(yes.sum()))
            qacc.append(float((yes == truth).mean()))
            _, _, term, trunc, _ = env.step(env.library.index[oracle])
            if term or trunc:
                break
    return {"task": task, "prior": provider.name, "is_language_model": provider.is_language_model,
            "decisions": len(hit), "oracle_yes": float(np.mean(hit)),
            "only_oracle_yes": float(np.mean(only)), "yes_per_decision": float(np.mean(n_yes)),
            "question_accuracy": float(np.mean(qacc))}
