"""PPO for the high-level policy, on TorchRL (paper Sec. 4: "The high-level policies are also
trained using PPO where the sub-tasks are treated as actions").

The paper's biased action selection ``a ~ Categorical(pi(s) + lambda * p_CS(s))`` is the actor:
its logits are the policy head plus the tensordict entry ``prior_bias`` (= lambda * p_CS), which
is stored with each transition at collection time. The loss (TorchRL's ``ClipPPOLoss``, whose
terms :meth:`PPOLearner.loss_terms` computes on the tensors with the same operations) recomputes
the distribution from the stored batch, so it sees the same bias and the importance ratio
compares the policy that actually sampled with the updated one (it is exactly 1 on fresh data).

Advantages come from TorchRL's GAE with a per-transition discount: ``gamma ** k``, where ``k`` is
the option's duration in primitive steps (``learner.discount=smdp``), or ``gamma`` per decision
(``learner.discount=decision``); :mod:`llmhrl.learners.discount` defines both.
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict
from torch import nn
from torchrl.objectives.value.functional import generalized_advantage_estimate

from llmhrl.learners.actor_critic import ActorCritic, distinct_row_index
from llmhrl.learners.discount import transition_discount
from llmhrl.learners.settings import PPOConfig  # noqa: F401  (re-exported)

# ClipPPOLoss's floor for the advantages' standard deviation (torchrl's _standardize)
_STD_EPS = torch.finfo(torch.float).resolution


class PPOLearner(ActorCritic):
    """The high-level PPO learner: ``act`` for collection, ``update`` on a [T, N] batch, with GAE
    advantages (:meth:`advantages`) and the clipped-ratio loss (:meth:`loss_terms`)."""

    def loss_td(self, mb: TensorDict) -> TensorDict:
        """TorchRL's ``ClipPPOLoss`` terms on a flat minibatch (the shared trunk runs once, here):
        the reference that :meth:`loss_terms` computes without its TensorDict machinery."""
        return self.loss(self.common(mb))

    def loss_terms(self, mb) -> dict[str, torch.Tensor]:
        """The terms of ``ClipPPOLoss`` (as configured here: normalized advantages, analytic
        entropy, l2 critic, mean reduction) for a flat minibatch, a dict or TensorDict of
        tensors: its operations in its order, on the tensors directly, so the same values and,
        the autograd graph being the same, the same gradients bit for bit (tested against
        :meth:`loss_td`, with ``dedupe`` off). ``ClipPPOLoss`` also clones and re-wraps the
        minibatch, builds a ``Categorical`` with its argument checks, and logs ratios and the
        explained variance on every call, a cost of its own per minibatch (docs/performance.md). With
        ``dedupe`` (the default) the networks run once per distinct observation of the
        minibatch: the same terms and gradients up to float summation order."""
        obs = [mb[k] for k in self.obs_keys]
        distinct = self._distinct(obs) if self.dedupe else None
        if distinct is None:
            hidden = self.trunk(*obs)
            logits = self._logits(hidden, mb)
        else:
            hidden, logits = self._distinct_forward(obs, mb, *distinct)
        adv = mb["advantage"]
        adv = (adv - adv.mean()) / adv.std().clamp_min(_STD_EPS)
        prev = mb["action_log_prob"]
        logits = logits - logits.logsumexp(dim=-1, keepdim=True)  # Categorical(logits=...)
        action, log_pmf = torch.broadcast_tensors(mb["action"].long().unsqueeze(-1), logits)
        log_prob = log_pmf.gather(-1, action[..., :1]).squeeze(-1)  # Categorical.log_prob
        log_weight = (log_prob - prev).unsqueeze(-1)
        kl_approx = (prev - log_prob).unsqueeze(-1)
        gain1 = log_weight.exp() * adv
        log_weight_clip = log_weight.clamp(*self.loss._clip_bounds)
        clip_fraction = (log_weight_clip != log_weight).to(log_weight.dtype).mean()
        gain2 = log_weight_clip.exp() * adv
        gain = torch.stack([gain1, gain2], -1).min(dim=-1).values
        # Categorical.entropy: -(clamp(logits, min) * softmax(logits)).sum(-1)
        p_log_p = torch.clamp(logits, min=torch.finfo(logits.dtype).min) * torch.softmax(logits, dim=-1)
        entropy = (-p_log_p.sum(-1)).unsqueeze(-1)
        if not bool(entropy.isfinite().all()):  # where ClipPPOLoss would estimate it by sampling
            raise FloatingPointError("the policy's entropy is not finite (NaN or inf in its logits)")
        loss_entropy = -self.loss.entropy_coeff * entropy
        value = self.value_head(hidden)
        if distinct is not None:
            value = value.index_select(0, distinct[1])
        loss_critic = self.loss.critic_coeff * nn.functional.mse_loss(mb["value_target"], value,
                                                                  reduction="none")
        return {"loss_objective": (-gain).mean(), "clip_fraction": clip_fraction,
                "kl_approx": kl_approx.detach().mean(), "entropy": entropy.detach().mean(),
                "loss_entropy": loss_entropy.mean(), "loss_critic": loss_critic.mean()}

    # A minibatch repeats observations: a skill that fails at once leaves the observation as it
    # was, and an early policy picks many (KeyCorridor v1: about 50 distinct of 256 then). The
    # networks then run on the distinct observations only (:meth:`_distinct_forward`).
    dedupe = True

    @staticmethod
    def _distinct(obs: list[torch.Tensor]):
        """``(first, which)`` of the minibatch's distinct observations (all keys together), or
        None where every observation is distinct."""
        n = obs[0].shape[0]
        first, which = distinct_row_index(torch.cat([o.reshape(n, -1).long() for o in obs], 1))
        return None if len(first) == n else (first, which)

    def _distinct_forward(self, obs, mb, first, which):
        """The trunk and the policy head on the distinct observations, each row's logits then
        picked and its own prior bias added: ``head(s)[which] + prior_bias``, the values of
        ``head(s) + prior_bias`` row by row (the head's output plus 0 is itself), and in the
        backward each distinct observation gets the sum of its rows' gradients. Returns the
        distinct rows' ``hidden`` [U, H] (for the value head) and every row's logits [B, A]."""
        hidden = self.trunk(*(o.index_select(0, first) for o in obs))
        text = mb.get(self.text_key, None)  # the plain head reads none
        text = None if text is None else text.index_select(0, first)
        head = self.net(hidden, text, hidden.new_zeros(()))
        return hidden, head.index_select(0, which) + mb["prior_bias"]

    def backward(self, mb, terms=None) -> dict:
        """One minibatch's loss, its gradients and their clipping, before the optimizer's step;
        returns the loss terms, computed by ``terms`` (default :meth:`loss_terms`;
        :meth:`loss_td` gives the same through ``ClipPPOLoss``)."""
        out = (terms or self.loss_terms)(mb)
        loss = out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]
        self.optim.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(self.params, self.cfg.max_grad_norm)
        return out

    # -- learning ----------------------------------------------------------------------
    @torch.no_grad()
    def advantages(self, batch: TensorDict, next_value: torch.Tensor) -> None:
        """GAE over a [T, N] batch with each transition's discount (``learner.discount``: gamma **
        duration, or gamma per decision)."""
        value = batch["state_value"]  # [T, N, 1]
        next_values = torch.cat([value[1:], next_value.unsqueeze(0)], 0)
        gamma = transition_discount(self.cfg.gamma, batch["duration"], self.cfg.discount).unsqueeze(-1)
        done = batch["done"].unsqueeze(-1)
        # bootstrap_truncated=false: a time limit is the episode's end (what the task's limits
        # mean when the observation does not show the time left)
        terminated = (batch["terminated"] if self.cfg.bootstrap_truncated else batch["done"]).unsqueeze(-1)
        # The value after a reset is not the bootstrap target: cut at episode ends and
        # bootstrap truncations from the stored value of the true next state.
        next_values = torch.where(done, batch["next_state_value"], next_values)
        adv, target = generalized_advantage_estimate(
            gamma.transpose(0, 1), self.cfg.gae_lambda, value.transpose(0, 1),
            next_values.transpose(0, 1), batch["reward"].unsqueeze(-1).transpose(0, 1),
            done.transpose(0, 1), terminated.transpose(0, 1), time_dim=-2,
        )
        batch["advantage"] = adv.transpose(0, 1)
        batch["value_target"] = target.transpose(0, 1)

    def update(self, batch: TensorDict, generator: torch.Generator) -> dict[str, float]:
        flat = batch.reshape(-1)
        n = flat.batch_size[0]
        flat = {k: flat[k] for k in self.loss_keys}
        stats: dict[str, list[float]] = {}
        for _ in range(self.cfg.epochs):
            perm = torch.randperm(n, generator=generator).to(self.device)
            # one gather per key and epoch; each minibatch is then a slice of it (the same rows
            # in the same order as indexing with the permutation's slice)
            shuffled = {k: v[perm] for k, v in flat.items()}
            for start in range(0, n, self.cfg.minibatch_size):
                end = start + self.cfg.minibatch_size
                out = self.backward({k: v[start:end] for k, v in shuffled.items()})
                self.optim.step()
                for k in ("loss_objective", "loss_critic", "entropy", "clip_fraction", "kl_approx"):
                    stats.setdefault(k, []).append(float(out[k].detach().mean()))
        return {k: float(np.mean(v)) for k, v in stats.items()}
