"""The Hydra entry point of ``llmhrl train``, kept light: composing the config, launching a
sweep's jobs or failing on a bad override needs Hydra and the config resolvers only, so torch and
the learners are imported by the job that trains (in a sweep, by each worker), not before."""

from __future__ import annotations

import json
import hydra
from omegaconf import DictConfig

from llmhrl.runner import resolvers  # noqa: F401  (the config's resolvers, needed to compose it)
from llmhrl.runner.conf import CONF_DIR


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="config")
def main(cfg: DictConfig) -> float:
    from llmhrl.errors import RunRefused, UserError
    from llmhrl.runner import build

    try:
        build.check(cfg)  # a config's errors (a missing API key, a task of another env) before
        from llmhrl.runner.train import run_dir, train  # torch and the learners are imported

        result = train(cfg, run_dir(), checked=True)
    except UserError as e:  # a user's setting, a prior that cannot answer: its message, not a traceback
        raise RunRefused(f"Error: {e}") from None
    # the final evaluation's success and the run's training steps (eval.json's env_steps are the
    # evaluation's own steps: beside success_rate they read as the steps trained)
    print(json.dumps({**{k: result.get(k) for k in ("task", "method", "seed", "train_prior")},
                      "success_rate": result["success_rate"], "eval_episodes": result.get("episodes"),
                      "train_env_steps": result.get("train_env_steps")}))
    return result["success_rate"]
