"""Benchmark (not a test): the PPO learner's parts on one minibatch of a real rollout.

    python experiments/profile_update.py [--threads 1] [--reps 30] [OVERRIDE ...]

Builds the run's environments and learner from the config (default ``task=key_corridor_v1
method=vanilla``), collects one rollout of 16 x 32 decisions, and times, in milliseconds per
call (the mean of ``--reps`` after two warm-up calls):

- ``minibatch``: the loss's forward and backward on 256 transitions and the gradient clipping
  (what ``PPOLearner.update`` does per minibatch, less Adam's step);
- ``minibatch_clip_ppo_loss``: the same with TorchRL's ``ClipPPOLoss`` computing the terms;
- ``trunk``, ``encoder``, ``head``, ``value``: each part's forward and backward on its own;
- ``act``: one collection step's forward for the 16 environments (``PPOLearner.act``).

Compare commits by running it in a worktree of each (``PYTHONPATH=<worktree>``) on an otherwise
idle machine; the numbers vary by 10-20% from run to run on a shared VM.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import torch
from hydra import compose, initialize_config_dir

from llmhrl.runner import build, machine

ROOT = Path(__file__).resolve().parents[1]


def per_call_ms(fn, reps: int) -> float:
    fn()
    fn()
    t0 = time.perf_counter()
    for _ in range(reps):
        fn()
    return round((time.perf_counter() - t0) / reps * 1000, 2)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--reps", type=int, default=30)
    ap.add_argument("overrides", nargs="*", default=["task=key_corridor_v1", "method=vanilla"])
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    machine.keep_freed_memory()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base=None):
        cfg = compose("config", overrides=a.overrides)
    torch.manual_seed(0)
    envs = [build.option_env(cfg) for _ in range(cfg.learner.num_envs)]
    learner = build.learner(cfg, envs[0])
    collector = build.collector(cfg, learner, envs)
    batch = collector.collect(cfg.learner.rollout_len, None, 0.0)
    learner.advantages(batch, learner.value(learner.obs_td(collector.obs)))
    flat = batch.reshape(-1).select(*learner.loss_keys)
    mb = flat[torch.randperm(flat.batch_size[0])[: cfg.learner.minibatch_size]]
    obs = [mb[k] for k in learner.obs_keys]
    text = mb.get(learner.text_key, None)
    hidden = learner.trunk(*obs).detach().requires_grad_()

    step = learner.obs_td(collector.obs)
    step["prior_bias"] = torch.zeros(len(envs), learner.n_actions)
    parts = {
        "minibatch": lambda: learner.backward(mb),  # what update does per minibatch, less the step
        # the same with TorchRL's ClipPPOLoss computing the terms (the same numbers)
        "minibatch_clip_ppo_loss": lambda: learner.backward(mb, learner.loss_td),
        "trunk": lambda: learner.trunk(*obs).sum().backward(),
        "encoder": lambda: learner.trunk.encoder(*obs).sum().backward(),
        "head": lambda: learner.net(hidden, text, mb["prior_bias"]).sum().backward(),
        "value": lambda: learner.value_head(hidden).sum().backward(),
        "act": lambda: learner.act(step.clone()),
    }
    result = {k: per_call_ms(f, a.reps) for k, f in parts.items()}
    print(json.dumps({"overrides": a.overrides, "threads": a.threads, "ms_per_call": result,
                      "minibatch_size": cfg.learner.minibatch_size, "skills": learner.n_actions,
                      "encoder_out": learner.trunk.encoder.out_dim}))


if __name__ == "__main__":
    main()
