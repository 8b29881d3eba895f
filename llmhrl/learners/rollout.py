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
        frames = []
        n = len(self.envs)
        dev = self.learner.device
        for _ in range(steps):
            td = self.learner.obs_td(self.obs)
            if prior_fn is not None and lam > 0:
                td["prior_bias"] = (lam * prior_fn(self.envs)).to(dev)
            else:
                td["prior_bias"] = torch.zeros(n, self.n_actions, device=dev)
            self.learner.act(td)
            actions = td["action"].tolist()
            rewards, durations, terms, truncs, next_obs = [], [], [], [], []
            for i, (env, a) in enumerate(zip(self.envs, actions)):
                obs, r, term, trunc, info = env.step(a)
                self.ep_return[i] += r
                rewards.append(r)
                durations.append(info["duration"])
                terms.append(term)
                truncs.append(trunc)
                next_obs.append(obs)
                if term or trunc:
                    self.finished.append({"success": info["success"], "return": self.ep_return[i],
                                          "decisions": env.decisions})
                    self.ep_return[i] = 0.0
                    obs, _ = env.reset()
                self.obs[i] = obs
            td["reward"] = torch.tensor(rewards, dtype=torch.float32, device=dev)
            td["duration"] = torch.tensor(durations, dtype=torch.long, device=dev)
            td["terminated"] = torch.tensor(terms, device=dev)
            td["done"] = torch.tensor(terms, device=dev) | torch.tensor(truncs, device=dev)
            # Value of the true next state, used to bootstrap truncated episodes.
            nsv = torch.zeros(n, 1, device=dev)
            cut = [i for i in range(n) if truncs[i] and not terms[i]]
            if cut:
                nsv[cut] = self.learner.value(self.learner.obs_td([next_obs[i] for i in cut]))
            td["next_state_value"] = nsv
            frames.append(td)
        return torch.stack(frames, 0)

    def drain(self) -> list[dict]:
        out, self.finished = self.finished, []
        return out
