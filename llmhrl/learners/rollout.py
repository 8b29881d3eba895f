"""Collection of high-level transitions from a list of option environments.

One loop for every environment and every method: at each decision the prior function (if any)
gives ``p_CS`` for every env, the actor samples from ``pi(s) + lambda * p_CS`` and the bias is
stored with the transition. The envs only need ``reset(seed)`` / ``step(a)`` returning the
option-env tuple with ``info["duration"]`` and ``info["success"]``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import torch
from tensordict import TensorDict

PriorFn = Callable[[Sequence], torch.Tensor]  # envs -> [N, A] p_CS


class Collector:
    """Steps ``envs`` in lockstep, resetting each env when its episode ends."""

    def __init__(self, envs: Sequence, learner, n_actions: int, seed: int):
        self.envs, self.learner, self.n_actions = list(envs), learner, n_actions
        self.obs = [e.reset(seed=seed * 10_000 + i)[0] for i, e in enumerate(self.envs)]
        self.ep_return = np.zeros(len(self.envs))
        self.finished: list[dict] = []  # episodes finished since the last drain

    @property
    def env_steps(self) -> int:
        return sum(e.env_steps for e in self.envs)

    def collect(self, steps: int, prior_fn: PriorFn | None, lam: float) -> TensorDict:
        """A [steps, N] batch: each decision's observations, ``prior_bias``, ``action``,
        ``action_log_prob``, ``state_value``, ``reward``, ``duration``, ``terminated``, ``done``
        and ``next_state_value``. Each step's tensors go into per-key lists (the learner's
        ``act`` fills a dict of them), stacked once at the end: the same values as stacking one
        TensorDict per step, without building and indexing a TensorDict 6 times per step."""
        n = len(self.envs)
        learner = self.learner
        dev = learner.device
        columns: dict[str, list[torch.Tensor]] = {}
        rewards, durations, terms, dones = [], [], [], []
        nsv = torch.zeros(steps, n, 1, device=dev)
        for t in range(steps):
            frame = learner.obs_tensors(self.obs)
            if prior_fn is not None and lam > 0:
                frame["prior_bias"] = (lam * prior_fn(self.envs)).to(dev)
            else:
                frame["prior_bias"] = torch.zeros(n, self.n_actions, device=dev)
            learner.act(frame)
            actions = frame["action"].tolist()
            step_r, step_d, step_t, step_done, next_obs, cut = [], [], [], [], [], []
            for i, (env, a) in enumerate(zip(self.envs, actions)):
                obs, r, term, trunc, info = env.step(a)
                self.ep_return[i] += r
                step_r.append(r)
                step_d.append(info["duration"])
                step_t.append(bool(term))
                step_done.append(bool(term or trunc))
                if trunc and not term:  # bootstrapped from the value of the true next state
                    cut.append(i)
                    next_obs.append(obs)
                if term or trunc:
                    self.finished.append({"success": info["success"], "return": self.ep_return[i],
                                          "decisions": env.decisions})
                    self.ep_return[i] = 0.0
                    obs, _ = env.reset()
                self.obs[i] = obs
            rewards.append(step_r)
            durations.append(step_d)
            terms.append(step_t)
            dones.append(step_done)
            if cut:
                nsv[t, cut] = learner.value(learner.obs_td(next_obs))
            for k, v in frame.items():
                columns.setdefault(k, []).append(v)
        batch = {k: torch.stack(v, 0) for k, v in columns.items()}
        batch["reward"] = torch.tensor(rewards, dtype=torch.float32, device=dev)
        batch["duration"] = torch.tensor(durations, dtype=torch.long, device=dev)
        batch["terminated"] = torch.tensor(terms, device=dev)
        batch["done"] = torch.tensor(dones, device=dev)
        batch["next_state_value"] = nsv
        return TensorDict(batch, batch_size=[steps, n])

    def drain(self) -> list[dict]:
        out, self.finished = self.finished, []
        return out
