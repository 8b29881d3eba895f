"""The actor-critic that the PPO and the IMPALA learner share: the observation encoder and trunk,
the policy head that scores each skill from its description (with the stored ``prior_bias`` added
to its logits: the paper's ``pi(s) + lambda * p_CS``), the value head, their optimizer and
collection. :mod:`llmhrl.learners.ppo` and :mod:`llmhrl.learners.impala` add their advantages and
updates."""

from __future__ import annotations

import math

import numpy as np
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.modules import ProbabilisticActor, ValueOperator
from torchrl.objectives import ClipPPOLoss

from llmhrl.learners.settings import ActorCriticConfig


class ObsEncoder(nn.Module):
    """Embeds the integer observation arrays and concatenates them.

    Arrays of rank >= 3 are grids of multi-channel cells (MiniGrid's ``type, color, state``):
    each channel has its own table and a cell's embedding is their sum, so the grid costs
    ``cells * embed_dim`` inputs. Other arrays (goal tokens, carried object, last skills) embed
    each element. Tables start small so that the first Adam steps do not swamp the value head.
    """

    def __init__(self, spec: dict[str, tuple[tuple[int, ...], int]], embed_dim: int):
        super().__init__()
        self.keys = sorted(spec)
        self.grid = {k: len(spec[k][0]) >= 3 for k in self.keys}
        self.embeds = nn.ModuleDict()
        self.out_dim = 0
        for k in self.keys:
            shape, n = spec[k]
            if self.grid[k]:
                sizes = n if isinstance(n, tuple) else (n,) * shape[-1]
                self.embeds[k] = nn.ModuleList(FastEmbedding(m, embed_dim) for m in sizes)
                self.out_dim += int(np.prod(shape[:-1])) * embed_dim
            else:
                self.embeds[k] = FastEmbedding(n, embed_dim)
                self.out_dim += int(np.prod(shape)) * embed_dim
        for m in self.modules():
            if isinstance(m, nn.Embedding):
                nn.init.normal_(m.weight, std=0.1)
        self.ndims = [len(spec[k][0]) for k in self.keys]

    def forward(self, *obs: torch.Tensor, cache: dict | None = None) -> torch.Tensor:
        """``cache`` (collection only, emptied whenever the parameters change) keeps the
        combined cell tables from one call to the next."""
        parts = []
        for k, nd, x in zip(self.keys, self.ndims, obs):
            x = x.long()
            if self.grid[k]:
                e = self._cells(self.embeds[k], x, cache, k)
                parts.append(e.flatten(start_dim=e.dim() - nd))
            else:
                e = self.embeds[k](x)
                parts.append(e.flatten(start_dim=e.dim() - nd - 1))
        return torch.cat(parts, dim=-1)

    def split(self, *obs: torch.Tensor):
        """The encoding of a flat batch split into the input positions (a grid cell, a goal
        token: ``embed_dim`` columns of :meth:`forward`'s output each) whose index differs between
        its rows and those where it is the same in every row: ``(x_var [B, V * d], e_const
        [C * d], pos_var [V], pos_const [C])``, the embeddings of each part and the positions in
        :meth:`forward`'s order (its output's columns ``p * d ... p * d + d - 1`` for position
        p). None where no position is the same in every row, the batch is not flat or has fewer
        than 2 rows, or a grid's channels have no combined table."""
        var, const, pos_var, pos_const = [], [], [], []
        off = 0
        for k, nd, x in zip(self.keys, self.ndims, obs):
            if x.dim() != nd + 1 or x.shape[0] < 2:
                return None
            x = x.long()
            if self.grid[k]:
                found = self._cell_index(self.embeds[k], x)
                if found is None:
                    return None
                table, idx = found
            else:
                table, idx = self.embeds[k].weight, x
            idx = idx.reshape(x.shape[0], -1)
            same = (idx == idx[:1]).all(0)
            pos_v, pos_c = (~same).nonzero().squeeze(1), same.nonzero().squeeze(1)
            pos_var.append(pos_v + off)
            pos_const.append(pos_c + off)
            var.append(_lookup(table, idx.index_select(1, pos_v)).flatten(1))
            const.append(_lookup(table, idx[0].index_select(0, pos_c)).reshape(-1))
            off += idx.shape[1]
        pos_const = torch.cat(pos_const)
        if len(pos_const) == 0:
            return None
        return torch.cat(var, 1), torch.cat(const), torch.cat(pos_var), pos_const

    @staticmethod
    def _cell_index(tables: nn.ModuleList, x: torch.Tensor, cache: dict | None = None,
                    key: str = ""):
        """``(combined, index)`` with ``combined[index]`` each cell's embedding (see
        :meth:`_cells`); None where the channels' tables are too large to combine."""
        sizes = [t.num_embeddings for t in tables]
        if not (len(tables) > 1 and math.prod(sizes) <= _MAX_COMBINED_ROWS):
            return None
        combined = None if cache is None else cache.get(("cells", key))
        if combined is None:
            for c, table in enumerate(tables):
                w = table.weight.view(*(1,) * c, sizes[c], *(1,) * (len(tables) - c - 1), -1)
                combined = w if combined is None else combined + w
            combined = combined.reshape(-1, combined.shape[-1])
            if cache is not None:
                cache[("cells", key)] = combined
        index = x[..., 0]
        for c in range(1, len(sizes)):
            index = index * sizes[c] + x[..., c]
        # what each lookup would raise (amax over rows: amin over dims is 20x slower than min)
        if bool((x.min() < 0) | (x.reshape(-1, len(sizes)).amax(0) >= x.new_tensor(sizes)).any()):
            raise IndexError(f"an observation channel is outside its table (sizes {sizes})")
        return combined, index

    @staticmethod
    def _cells(tables: nn.ModuleList, x: torch.Tensor, cache: dict | None = None,
               key: str = "") -> torch.Tensor:
        """The sum of each channel's embedding, ``t0[x0] + t1[x1] + ...``, for every cell.

        Where the channels' tables are small, it is one lookup in the table of every combination,
        ``(t0[i] + t1[j]) + t2[k]`` (the same additions in the same order, so the same values),
        indexed by ``(x0 * n1 + x1) * n2 + x2``: one gather and one accumulation in the backward
        instead of one per channel. The parameters are the channels' tables either way."""
        found = ObsEncoder._cell_index(tables, x, cache, key)
        if found is not None:
            return _lookup(*found)
        return sum(table(x[..., c]) for c, table in enumerate(tables))


# the largest table of channel combinations built (MiniGrid's type x color x state is 198 rows)
_MAX_COMBINED_ROWS = 4096


class _LookupIndexAdd(torch.autograd.Function):
    """``weight[x]`` whose backward accumulates row by row: several times faster on CPU
    than the sort-based backward of ``nn.Embedding`` for small tables and large batches."""

    @staticmethod
    def forward(ctx, weight: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
        ctx.save_for_backward(x)
        ctx.num = weight.shape[0]
        return nn.functional.embedding(x, weight)

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        (x,) = ctx.saved_tensors
        d = grad.shape[-1]
        # on one thread: accumulating into a table of a few rows is several times slower on two
        # threads, and on one its sum order is fixed (row by row, in index order); index_put_
        # with accumulate gives the same sums as index_add_ (tested), faster (docs/performance.md,
        # "The embedding tables' backward")
        threads = torch.get_num_threads()
        torch.set_num_threads(1)
        try:
            gw = grad.new_zeros(ctx.num, d).index_put_((x.reshape(-1),), grad.reshape(-1, d),
                                                       accumulate=True)
        finally:
            torch.set_num_threads(threads)
        return gw, None


def _lookup(weight: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
    """``weight[x]``: through :class:`_LookupIndexAdd` where a gradient is recorded, else the plain
    lookup (the same values, without an autograd function's overhead on every collection step)."""
    if torch.is_grad_enabled():
        return _LookupIndexAdd.apply(weight, x)
    return nn.functional.embedding(x, weight)


class _SplitLinear(torch.autograd.Function):
    """``Linear(W, b)`` of a batch whose inputs at positions ``pos_const`` are ``e_const`` in every
    row: ``x_var @ W_var.T + (b + W_const @ e_const)``, where ``W_var`` and ``W_const`` are W's
    columns of the positions ``pos_var`` and ``pos_const`` (each position is ``d`` columns: one
    embedding). The backward writes W's gradient into one buffer, block by block (``g.T @ x_var``
    and ``outer(sum_b g_b, e_const)``), instead of autograd's zeroed buffer and scatter for each
    ``index_select`` of W."""

    @staticmethod
    def forward(ctx, x_var, e_const, pos_var, pos_const, weight, bias):
        h, k = weight.shape
        d = k // (len(pos_var) + len(pos_const))
        # W's columns of the varying inputs, then the shared ones: one copy, then two views
        wp = weight.view(h, -1, d).index_select(1, torch.cat([pos_var, pos_const])).view(h, k)
        v = x_var.shape[1]
        out = torch.addmm(torch.addmv(bias, wp[:, v:], e_const), x_var, wp[:, :v].t())
        ctx.save_for_backward(x_var, e_const, pos_var, pos_const, wp)
        ctx.d = d
        return out

    @staticmethod
    def backward(ctx, g):
        x_var, e_const, pos_var, pos_const, wp = ctx.saved_tensors
        h, d, v = wp.shape[0], ctx.d, x_var.shape[1]
        g_sum = g.sum(0)
        gw = g.new_empty(wp.shape)
        blocks = gw.view(h, -1, d)
        blocks.index_copy_(1, pos_var, torch.mm(g.t(), x_var).view(h, -1, d))
        blocks.index_copy_(1, pos_const, torch.outer(g_sum, e_const).view(h, -1, d))
        return torch.mm(g, wp[:, :v]), torch.mv(wp[:, v:].t(), g_sum), None, None, gw, g_sum


class FastEmbedding(nn.Embedding):
    """``nn.Embedding`` with the same parameters and values and a faster CPU backward."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return _lookup(self.weight, x)


class Trunk(nn.Module):
    """Observation -> hidden features, shared by the policy and the value head."""

    def __init__(self, spec, cfg: PPOConfig):
        super().__init__()
        self.encoder = ObsEncoder(spec, cfg.embed_dim)
        self.net = nn.Sequential(nn.Linear(self.encoder.out_dim, cfg.hidden), nn.Tanh())

    def forward(self, *obs: torch.Tensor, cache: dict | None = None) -> torch.Tensor:
        """Where a gradient is recorded (the update's minibatches), the first layer multiplies
        only the inputs that differ between rows (:meth:`ObsEncoder.split`): the inputs that every
        row shares (MiniGrid's walls, a goal's padding: about half of KeyCorridor v1's 1576) add
        the same ``W_const @ e_const`` to every row, computed once and added to the bias. The
        same products, summed in another order; the gradients likewise (the shared inputs' as
        ``(sum_b g_b) e`` instead of ``sum_b (g_b e)``)."""
        if cache is None and torch.is_grad_enabled():
            split = self.encoder.split(*obs)
            if split is not None:
                lin = self.net[0]
                return self.net[1](_SplitLinear.apply(*split, lin.weight, lin.bias))
        return self.net(self.encoder(*obs, cache=cache))


class PolicyNet(nn.Module):
    """logits = pi(s) + prior_bias, the paper's Categorical(pi(s) + lambda * p_CS).

    pi(s) scores each skill from its description: the skill's words are embedded with the same
    table as the goal's words, and their dot products with every goal position are features of
    that skill's logit. A policy can then learn "pick the key whose color the goal names" once
    for all colors, instead of once per output unit.
    """

    def __init__(self, spec, n_actions: int, cfg: PPOConfig, skill_tokens: np.ndarray | None,
                 vocab_size: int = 0, text_key: str = "goal_tokens"):
        super().__init__()
        if skill_tokens is None:  # plain head: one output unit per skill
            self.words = None
            self.head = nn.Sequential(nn.Linear(cfg.hidden, cfg.hidden), nn.Tanh(),
                                      nn.Linear(cfg.hidden, n_actions))
        else:
            d = cfg.word_dim
            self.register_buffer("skill_tokens", torch.as_tensor(skill_tokens, dtype=torch.long))
            self.words = FastEmbedding(vocab_size, d)
            n_match = skill_tokens.shape[1] * spec[text_key][0][0]
            # The first layer of the per-skill MLP on [h, skill words, matches] is split into its
            # three blocks, so the state and skill parts are computed once, not once per pair.
            self.head_state = nn.Linear(cfg.hidden, cfg.head_hidden)
            self.head_skill = nn.Linear(skill_tokens.shape[1] * d, cfg.head_hidden, bias=False)
            self.head_match = nn.Linear(n_match, cfg.head_hidden, bias=False)
            self.head = nn.Sequential(nn.Tanh(), nn.Linear(cfg.head_hidden, 1))
        with torch.no_grad():  # near-uniform initial policy, so the prior decides early choices
            self.head[-1].weight.mul_(0.01)
            self.head[-1].bias.zero_()

    def forward(self, h: torch.Tensor, text: torch.Tensor, prior_bias: torch.Tensor,
                cache: dict | None = None) -> torch.Tensor:
        """``cache`` (the learner's, emptied whenever the parameters change) keeps each goal's
        part of the head, and the last batch's goals with theirs, from one call to the next."""
        if self.words is None:
            return self.head(h) + prior_bias
        # A batch holds few distinct goals (a task has one, or one per layout): everything that
        # depends on the goal and the skill only is computed once per distinct goal, and each
        # state picks its goal's row.
        if cache is None:
            goals, which = distinct_rows(text)
            per_goal = self.per_goal(goals)
        else:  # the envs' goals change only where an episode ends: the last step's are kept
            key = (text.shape, text.cpu().numpy().tobytes())
            last = cache.get("text")
            if last is None or last[0] != key:
                goals, which = distinct_rows(text)
                last = cache["text"] = (key, self._cached(goals, cache), which)
            _, per_goal, which = last
        out = self.head[1]
        args = (per_goal, which, self.head_state(h), out.weight, out.bias)
        logits = _TanhLinear1.apply(*args) if torch.is_grad_enabled() else _tanh_linear1(*args)
        return logits.t() + prior_bias  # [B, A]

    def per_goal(self, goals: torch.Tensor) -> torch.Tensor:
        """The goal-and-skill part of the per-skill head's first layer, [A, G, H] for [G, L] goals."""
        goal = self.words(goals.long())  # [G, L, d]
        skills = self.words(self.skill_tokens)  # [A, T, d]
        # The first layer on [h, skill words, matches], where the matches are
        # m[g,a,t,l] = <skill[a,t], goal[g,l]> / sqrt(d), as one matrix product laid out [A, G, H]
        # without materializing m:  sum_{t,l} W[h,t,l] m[g,a,t,l] + sum_{t,d} S[h,t,d] skill[a,t,d]
        #   = sum_{t,d} skill[a,t,d] * (sum_l W[h,t,l] goal[g,l,d] / sqrt(d) + S[h,t,d]).
        # q is built as [G, H, T*d], contiguous, and enters the product transposed (no copy).
        a, t, d = skills.shape
        g, length = goal.shape[:2]
        hh = self.head_state.out_features
        q = torch.matmul(self.head_match.weight.view(hh * t, length), goal)  # [G, H*T, d]
        q = torch.add(self.head_skill.weight.view(1, hh, t * d), q.view(g, hh, t * d), alpha=d ** -0.5)
        return torch.mm(skills.reshape(a, t * d), q.view(g * hh, t * d).t()).view(a, g, hh)

    def _cached(self, goals: torch.Tensor, cache: dict) -> torch.Tensor:
        """:meth:`per_goal` with each goal's [A, H] slice kept in ``cache`` (keyed by its tokens):
        during collection the parameters stay fixed, and the envs' goals repeat from step to step.
        A goal's slice is the same whichever other goals it is computed with (tested)."""
        keys = [row.tobytes() for row in goals.cpu().numpy()]
        new = [i for i, k in enumerate(keys) if k not in cache]
        if new:
            part = self.per_goal(goals[new])
            for j, i in enumerate(new):
                cache[keys[i]] = part[:, j]
        return torch.stack([cache[k] for k in keys], 1)


def distinct_rows(x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``(rows, which)`` with ``rows[which] == x``: the distinct rows of an integer matrix.

    Rows are told apart by a hash (one ``unique`` over B numbers, not a sort of B rows), and the
    result is checked: on a collision it falls back to ``torch.unique(dim=0)``."""
    first, which = distinct_row_index(x)
    return x.reshape(x.shape[0], -1).long()[first], which


def distinct_row_index(x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``(first, which)``: one row index of each distinct row of ``x`` [B, ...] and each row's
    group, so that ``x[first][which] == x`` (:func:`distinct_rows`' search)."""
    n = x.shape[0]
    if n <= 1:
        return torch.zeros(n, dtype=torch.long, device=x.device), torch.zeros(n, dtype=torch.long, device=x.device)
    x = x.reshape(n, -1).long()
    weights = _hash_weights(x.shape[1], x.device)
    key = (x * weights).sum(1)  # wraps around in int64, which a hash may
    keys, which = torch.unique(key, return_inverse=True)
    first = torch.empty(len(keys), dtype=torch.long, device=x.device)
    first.scatter_(0, which, torch.arange(n, device=x.device))  # one row of each group
    if not torch.equal(x[first][which], x):  # a hash collision
        _, which = torch.unique(x, dim=0, return_inverse=True)
        first = torch.empty(int(which.max()) + 1, dtype=torch.long, device=x.device)
        first.scatter_(0, which, torch.arange(n, device=x.device))
    return first, which


_HASH_WEIGHTS: dict = {}


def _hash_weights(n: int, device) -> torch.Tensor:
    key = (n, str(device))
    if key not in _HASH_WEIGHTS:
        gen = torch.Generator().manual_seed(12345)  # fixed: does not touch the run's RNG
        w = torch.randint(1, 2**62, (n,), generator=gen, dtype=torch.long) | 1
        _HASH_WEIGHTS[key] = w.to(device)
    return _HASH_WEIGHTS[key]


def _tanh_hidden(per_goal: torch.Tensor, which: torch.Tensor, state: torch.Tensor) -> torch.Tensor:
    # the add in place onto the gathered rows: the broadcast add with the [B, H] operand first
    # writes its output in a strided order, measured 30x slower
    return per_goal.index_select(1, which).add_(state).tanh_()


def _tanh_linear1(per_goal, which, state, weight, bias) -> torch.Tensor:
    """:class:`_TanhLinear1`'s forward where no gradient is recorded (the same operations)."""
    return torch.matmul(_tanh_hidden(per_goal, which, state), weight.view(-1)) + bias


class _TanhLinear1(torch.autograd.Function):
    """``Linear(H, 1)(tanh(per_goal[:, which] + state)).squeeze(-1)``: the per-skill head's output
    layer on its [A, B, H] pre-activations, built from the per-goal [A, G, H] part and the
    per-state [B, H] part.

    The same function as the separate operations, computed on one [A, B, H] buffer that this
    function owns: the gather, the add and ``tanh`` run in place in it, and the backward turns it
    into the pre-activations' gradient in place (``(1 - th * th) * w * grad``, the same roundings
    in the same order) before reducing that onto the two parts. The buffer is the largest tensor
    of the update (3.6 MB on KeyCorridor v1); as separate operations it was allocated and
    written five times per minibatch."""

    @staticmethod
    def forward(ctx, per_goal: torch.Tensor, which: torch.Tensor, state: torch.Tensor,
                weight: torch.Tensor, bias: torch.Tensor) -> torch.Tensor:
        th = _tanh_hidden(per_goal, which, state)
        ctx.save_for_backward(th, weight, which)
        ctx.groups = per_goal.shape[1]
        return torch.matmul(th, weight.view(-1)) + bias

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        th, weight, which = ctx.saved_tensors
        gw = torch.matmul(grad.reshape(1, -1), th.reshape(-1, th.shape[-1]))  # [1, H]
        gpre = th.mul_(th)  # th is not needed again (a second backward is refused: retain_graph)
        torch.sub(gpre.new_ones(()), gpre, out=gpre)
        gpre.mul_(weight.view(-1)).mul_(grad.unsqueeze(-1))
        g_state = gpre.sum(0)
        a, _, h = gpre.shape
        g_goal = gpre.new_zeros(a, ctx.groups, h).index_add_(1, which, gpre)
        return g_goal, None, g_state, gw, grad.sum().view(1)


def sample_categorical(probs: torch.Tensor) -> torch.Tensor:
    """One draw per row of ``probs`` [B, A], shape [B, 1]: what the ProbabilisticActor samples
    (``Categorical(logits).sample()``, which is ``torch.multinomial(probs, 1, True)``), with the
    same random numbers and the same result. For one sample multinomial computes
    ``argmax(probs / q)`` with ``q ~ Exp(1)`` (the Gumbel-max trick); this does that directly,
    without its argument checks, whose reductions and host synchronizations cost more than the
    draw on every collection step. Invalid probabilities still raise (one check)."""
    if not bool(torch.isfinite(probs).all()):
        raise ValueError("the policy's action probabilities contain NaN or inf")
    q = torch.empty_like(probs).exponential_(1)
    return torch.div(probs, q, out=q).argmax(-1, keepdim=True)


class ActorCritic:
    """What the PPO and the IMPALA learner share: the observation trunk, the policy head with the
    stored ``prior_bias``, the value head, their optimizer, collection (``act``) and the state
    they save. Each learner adds its own advantages and update (GAE and the clipped ratio;
    V-trace).

    The observation trunk is shared by actor and critic and computed once per minibatch: its
    output ``hidden`` is written into the minibatch before the heads run, so both losses train it
    and the encoder's forward and backward are not paid twice. ``loss`` is TorchRL's
    ``ClipPPOLoss`` over the actor and the critic: PPO's loss, and for both learners the holder
    of the heads' parameters (their order in the optimizer)."""

    def __init__(self, obs_spec: dict, n_actions: int, cfg: ActorCriticConfig,
                 skill_tokens: np.ndarray | None = None, vocab_size: int = 0,
                 text_key: str = "goal_tokens", device: str = "cpu"):
        self.cfg, self.n_actions = cfg, n_actions
        self.device = torch.device(device)
        self.obs_keys = sorted(obs_spec)
        self.text_key = text_key
        self.trunk = Trunk(obs_spec, cfg)
        self.net = PolicyNet(obs_spec, n_actions, cfg, skill_tokens if cfg.skill_head else None,
                             vocab_size, text_key)
        self.value_head = nn.Sequential(nn.Linear(cfg.hidden, cfg.hidden), nn.Tanh(), nn.Linear(cfg.hidden, 1))
        self.common = TensorDictModule(self.trunk, in_keys=self.obs_keys, out_keys=["hidden"])
        policy = TensorDictModule(self.net, in_keys=["hidden", text_key, "prior_bias"],
                                  out_keys=["logits"])
        self.actor = ProbabilisticActor(
            policy, in_keys=["logits"], distribution_class=torch.distributions.Categorical,
            return_log_prob=True, log_prob_key="action_log_prob",
        )
        self.critic = ValueOperator(self.value_head, in_keys=["hidden"])
        # functional=False: the loss runs the modules with their own parameters (the same
        # numbers) instead of swapping a copy of them in and out on every minibatch
        self.loss = ClipPPOLoss(
            self.actor, self.critic, clip_epsilon=getattr(cfg, "clip_epsilon", 0.2),  # IMPALA never clips (V-trace)
            entropy_coeff=cfg.entropy_coeff,
            critic_coeff=cfg.critic_coeff, loss_critic_type="l2", normalize_advantage=True,
            functional=False,
        )
        self.loss.set_keys(sample_log_prob="action_log_prob")
        # what the loss reads from a minibatch (indexing a minibatch copies only these)
        self.loss_keys = [*self.obs_keys, "prior_bias", "action", "action_log_prob", "advantage",
                          "value_target"]
        self.loss.to(self.device)  # the actor's and critic's modules, so the trunk too
        self.trunk.to(self.device)
        self.params = [*self.common.parameters(), *self.loss.parameters()]
        self.optim = torch.optim.Adam(self.params, lr=cfg.lr, eps=1e-5, fused=True)
        # what collection and evaluation derive from the parameters alone (the encoder's
        # combined cell tables, each goal's part of the skill head), kept while the parameters
        # stay as they are: an optimizer step or a loaded state empties it
        self._cache: dict = {}
        self.optim.register_step_post_hook(self._params_changed)

    def _params_changed(self, *_) -> None:
        self._cache.clear()

    # -- collection --------------------------------------------------------------------
    def obs_tensors(self, obs: list[dict[str, np.ndarray]]) -> dict[str, torch.Tensor]:
        """The observations of a list of envs as one [N, ...] long tensor per key."""
        return {k: torch.as_tensor(np.stack([o[k] for o in obs]), dtype=torch.long, device=self.device)
                for k in self.obs_keys}

    def obs_td(self, obs: list[dict[str, np.ndarray]]) -> TensorDict:
        return TensorDict(self.obs_tensors(obs), batch_size=[len(obs)])

    def _hidden(self, td: TensorDict, cache: dict | None = None) -> torch.Tensor:
        return self.trunk(*(td[k] for k in self.obs_keys), cache=cache)

    def _logits(self, h: torch.Tensor, td: TensorDict, cache: dict | None = None) -> torch.Tensor:
        # the plain head (skill_head=false) reads no text, and its observations may have none
        return self.net(h, td.get(self.text_key, None), td["prior_bias"], cache)

    @torch.no_grad()
    def act(self, td: TensorDict | dict, greedy: bool = False) -> TensorDict | dict:
        """Fills ``action``, ``action_log_prob`` and ``state_value`` into ``td`` (a TensorDict or
        a dict of tensors) and returns it; needs ``prior_bias``.
        The modules are called on tensors directly: the same operations as the TensorDict
        wrappers that the loss uses, without their per-call overhead."""
        h = self._hidden(td, self._cache)
        logits = self._logits(h, td, self._cache)
        if greedy:
            td["action"] = logits.argmax(-1)
        else:
            log_p = logits - logits.logsumexp(dim=-1, keepdim=True)
            action = sample_categorical(torch.softmax(log_p, dim=-1))  # [B, 1]
            td["action"] = action.squeeze(-1)
            td["action_log_prob"] = log_p.gather(-1, action).squeeze(-1)
        td["state_value"] = self.value_head(h)
        return td

    @torch.no_grad()
    def logits(self, td: TensorDict) -> torch.Tensor:
        """pi(s) + prior_bias for a batch of observations (``prior_bias`` must be set)."""
        return self._logits(self._hidden(td), td)

    @torch.no_grad()
    def value(self, td: TensorDict) -> torch.Tensor:
        return self.value_head(self._hidden(td))

    def state_dict(self) -> dict:
        return {"common": self.common.state_dict(), "actor": self.actor.state_dict(),
                "critic": self.critic.state_dict(), "optim": self.optim.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        self._params_changed()
        self.common.load_state_dict(state["common"])
        self.actor.load_state_dict(state["actor"])
        self.critic.load_state_dict(state["critic"])
        if "optim" in state:
            self.optim.load_state_dict(state["optim"])
