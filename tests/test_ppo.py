"""PPO pieces: the ratio on fresh data, SMDP GAE against a plain loop, the lambda schedule."""

import numpy as np
import pytest
import torch

from llmhrl.learners.rollout import Collector
from llmhrl.learners.schedules import lambda_at
from llmhrl.runner import build, machine


def _setup(tiny_cfg):
    cfg = tiny_cfg("prior=simulated", "prior.error_rate=0.2")
    torch.manual_seed(0)
    envs = [build.option_env(cfg) for _ in range(4)]
    learner = build.learner(cfg, envs[0])
    prior = build.prior_fn(build.prior_provider(cfg), envs[0].library.descriptions)
    return cfg, envs, learner, Collector(envs, learner, envs[0].n_actions, seed=0), prior


def test_ratio_is_one_on_fresh_data_with_nonzero_prior(tiny_cfg):
    cfg, envs, learner, collector, prior = _setup(tiny_cfg)
    batch = collector.collect(8, prior, lam=0.7)
    assert batch["prior_bias"].abs().sum() > 0
    learner.advantages(batch, learner.value(learner.obs_td(collector.obs)))
    out = learner.loss_td(batch.reshape(-1).clone())
    assert abs(float(out["mean_ratio"]) - 1.0) < 1e-5
    assert abs(float(out["max_ratio"]) - 1.0) < 1e-5
    # Without the stored prior the ratio is wrong: the bias is part of the behaviour policy.
    wrong = batch.reshape(-1).clone()
    wrong["prior_bias"] = torch.zeros_like(wrong["prior_bias"])
    assert abs(float(learner.loss_td(wrong)["max_ratio"]) - 1.0) > 1e-3


@pytest.mark.parametrize("bootstrap", [True, False])
def test_smdp_gae_matches_plain_loop(tiny_cfg, bootstrap):
    """learner.bootstrap_truncated=false: a truncation ends the episode as a termination does."""
    cfg, envs, learner, collector, prior = _setup(tiny_cfg)
    learner.cfg.bootstrap_truncated = bootstrap
    learner.cfg.discount = "smdp"  # gamma ** duration (the default discounts per decision: test_discount.py)
    batch = collector.collect(8, None, lam=0.0)
    T, N = batch.batch_size
    gen = torch.Generator().manual_seed(1)
    batch["reward"] = torch.rand(T, N, generator=gen)
    batch["duration"] = torch.randint(1, 10, (T, N), generator=gen)
    batch["done"][3, 1] = True
    batch["terminated"][3, 1] = True
    batch["done"][5, 2] = True  # a truncation: bootstraps from next_state_value
    batch["next_state_value"][5, 2] = 0.37
    nv = learner.value(learner.obs_td(collector.obs))
    learner.advantages(batch, nv)
    g, lm = learner.cfg.gamma, learner.cfg.gae_lambda
    v = batch["state_value"][..., 0]
    for n in range(N):
        adv = 0.0
        for t in reversed(range(T)):
            gamma = g ** float(batch["duration"][t, n])
            done, term = bool(batch["done"][t, n]), bool(batch["terminated"][t, n])
            nxt = float(nv[n, 0]) if t == T - 1 else float(v[t + 1, n])
            if done:
                nxt = 0.0 if term or not bootstrap else float(batch["next_state_value"][t, n, 0])
            delta = float(batch["reward"][t, n]) + gamma * nxt - float(v[t, n])
            adv = delta + (0.0 if done else gamma * lm * adv)
            assert abs(adv - float(batch["advantage"][t, n, 0])) < 1e-4
    # the truncation's own advantage: with the bootstrap, 0.37 discounted by its duration
    step = float(batch["reward"][5, 2]) - float(v[5, 2])
    step += g ** float(batch["duration"][5, 2]) * 0.37 if bootstrap else 0.0
    assert abs(float(batch["advantage"][5, 2, 0]) - step) < 1e-4


def test_lambda_schedule():
    assert lambda_at(0.0) == 1.0
    assert lambda_at(0.4, end_frac=0.8) == pytest.approx(0.5)
    assert lambda_at(0.9, end_frac=0.8) == 0.0
    assert lambda_at(1.0, end_frac=1.0) == 0.0
    xs = np.linspace(0, 1, 11)
    for kind in ("linear", "cosine", "exponential"):
        ys = [lambda_at(x, kind=kind) for x in xs]
        assert all(a >= b for a, b in zip(ys, ys[1:])) and ys[-1] == 0.0
    with pytest.raises(ValueError, match="unknown lambda schedule"):
        lambda_at(0.5, kind="step")


def test_skill_head_equals_its_explicit_formula():
    """The factorized skill head computes tanh(W_s h + W_k skill + W_m m) with the word matches
    m[b,a,t,l] = <skill[a,t], goal[b,l]> / sqrt(d), for every state b and skill a."""
    from llmhrl.learners.actor_critic import PolicyNet
    from llmhrl.learners.ppo import PPOConfig

    torch.manual_seed(0)
    cfg = PPOConfig(hidden=32, head_hidden=16, word_dim=8)
    tokens = np.random.RandomState(0).randint(0, 20, (7, 3))
    net = PolicyNet({"goal_tokens": ((10,), 20)}, 7, cfg, tokens, vocab_size=20)
    torch.nn.init.normal_(net.head[-1].weight)  # undo the near-zero init, so the check bites
    h, bias = torch.randn(6, 32), torch.randn(6, 7)
    distinct = torch.randint(0, 20, (6, 10))
    repeated = distinct[torch.tensor([2, 0, 2, 2, 5, 0])]  # what a batch of one task looks like
    for text in (distinct, repeated):
        goal, skills = net.words(text), net.words(net.skill_tokens)
        m = torch.einsum("atd,bld->batl", skills, goal) / 8 ** 0.5
        pre = (net.head_state(h).unsqueeze(1) + net.head_skill(skills.flatten(1))
               + net.head_match(m.flatten(-2)))
        expected = net.head(pre).squeeze(-1) + bias
        grad_expected = torch.autograd.grad(expected.square().sum(), list(net.parameters()))
        got = net(h, text, bias)
        assert got.shape == (6, 7)
        torch.testing.assert_close(got, expected, rtol=1e-5, atol=1e-5)
        # the per-goal computation sums the duplicates' gradients: the same gradient
        grad_got = torch.autograd.grad(got.square().sum(), list(net.parameters()))
        for gg, ge in zip(grad_got, grad_expected):
            torch.testing.assert_close(gg, ge, rtol=1e-4, atol=1e-5)


def test_distinct_rows_finds_every_row_even_on_a_hash_collision(monkeypatch):
    from llmhrl.learners import actor_critic as ppo

    x = torch.tensor([[1, 2, 3], [4, 5, 6], [1, 2, 3], [0, 0, 0], [4, 5, 6]])
    rows, which = ppo.distinct_rows(x)
    assert torch.equal(rows[which], x) and len(rows) == 3
    # every row hashes alike: the check sees it and the exact fallback answers
    monkeypatch.setattr(ppo, "_hash_weights", lambda n, device: torch.zeros(n, dtype=torch.long))
    rows, which = ppo.distinct_rows(x)
    assert torch.equal(rows[which], x) and len(rows) == 3
    rows, which = ppo.distinct_rows(x[:1])
    assert torch.equal(rows[which], x[:1])


def test_grid_cells_in_one_combined_table_give_the_per_channel_sum():
    """A cell is t0[type] + t1[color] + t2[state]; looked up in the table of their combinations
    it has the same value bit for bit, and the tables get the same gradient."""
    from llmhrl.learners.actor_critic import ObsEncoder

    torch.manual_seed(0)
    enc = ObsEncoder({"image": ((5, 5, 3), (11, 6, 3))}, embed_dim=8)
    x = torch.stack([torch.randint(0, n, (16, 5, 5)) for n in (11, 6, 3)], -1)
    tables = enc.embeds["image"]
    expected = sum(t(x[..., c]) for c, t in enumerate(tables)).flatten(1)
    got = enc(x)
    assert torch.equal(got, expected)
    w = torch.randn_like(got)
    g_exp = torch.autograd.grad((expected * w).sum(), list(enc.parameters()))
    g_got = torch.autograd.grad((got * w).sum(), list(enc.parameters()))
    for a, b in zip(g_got, g_exp):
        torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-6)
    bad = x.clone()
    bad[0, 0, 0, 1] = 6  # a color outside its table of 6
    with pytest.raises(IndexError, match="outside its table"):
        enc(bad)


def test_trunk_multiplies_only_the_inputs_that_differ_between_rows():
    """Where a gradient is recorded, the trunk's first layer takes the inputs that every row of
    the batch shares (walls, padding) as one vector added to the bias: the same layer up to float
    summation order, with the same gradients; a batch without shared inputs, or not flat, takes
    the plain layer."""
    from llmhrl.learners.actor_critic import Trunk
    from llmhrl.learners.ppo import PPOConfig

    torch.manual_seed(0)
    spec = {"image": ((5, 5, 3), (11, 6, 3)), "goal_tokens": ((6,), 20), "last_skills": ((2,), 9)}
    trunk = Trunk(spec, PPOConfig(hidden=32, embed_dim=4))
    n = 64
    image = torch.stack([torch.randint(0, m, (n, 5, 5)) for m in (11, 6, 3)], -1)
    image[:, 0] = image[:1, 0]  # a wall row, the same in every row of the batch
    image[:, :, 4] = image[:1, :, 4]
    goal = torch.randint(0, 20, (n, 6))
    goal[:, 3:] = 0  # padding
    last = torch.randint(0, 9, (n, 2))
    obs = [goal, image, last]  # the trunk's keys, sorted
    assert trunk.encoder.keys == ["goal_tokens", "image", "last_skills"]
    x_var, e_const, pos_var, pos_const = trunk.encoder.split(*obs)
    full = trunk.encoder(*obs)
    d = 4
    cols = lambda pos: (pos.unsqueeze(1) * d + torch.arange(d)).reshape(-1)  # noqa: E731
    assert len(pos_const) == 3 + 9 and len(pos_var) + len(pos_const) == 6 + 25 + 2
    assert torch.equal(full[:, cols(pos_var)], x_var)
    assert torch.equal(full[:, cols(pos_const)], e_const.expand(n, -1))

    w = torch.randn(n, 32)
    params = list(trunk.parameters())
    got = trunk(*obs)
    expected = trunk.net(full)
    layer = got.grad_fn.next_functions[0][0]  # tanh's input: the split layer ran
    assert type(layer).__name__ == "_SplitLinearBackward"
    torch.testing.assert_close(got, expected, rtol=0, atol=1e-6)
    g_got = torch.autograd.grad((got * w).sum(), params)
    g_exp = torch.autograd.grad((trunk.net(trunk.encoder(*obs)) * w).sum(), params)
    for a, b in zip(g_got, g_exp):
        torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-5)
    with torch.no_grad():  # collection and evaluation: the plain layer
        assert torch.equal(trunk(*obs), trunk.net(trunk.encoder(*obs)))

    same = [o[:1].expand(n, *o.shape[1:]) for o in obs]  # every input shared: no varying part
    torch.testing.assert_close(trunk(*same), trunk.net(trunk.encoder(*same)), rtol=0, atol=1e-6)
    distinct = [goal, image.clone(), last]
    distinct[1][:, 0, 0, 0] = torch.arange(n) % 11
    distinct[0][:, 3:] = torch.arange(n).unsqueeze(1) % 20
    distinct[1][:, :, 4, 0] = torch.arange(n).unsqueeze(1) % 11
    distinct[1][:, 0, :, 0] = torch.arange(n).unsqueeze(1) % 11
    assert trunk.encoder.split(*distinct) is None  # nothing shared: the plain layer
    assert trunk.encoder.split(*[o.unsqueeze(0) for o in obs]) is None  # [T, B, ...]: plain
    assert trunk.encoder.split(*[o[:1] for o in obs]) is None  # one row


def test_torch_threads_setting():
    import os

    assert machine.threads(3) == 3
    assert machine.threads("auto") == max(1, min(len(os.sched_getaffinity(0)), 8))  # not under Hydra
    with pytest.raises(machine.ThreadsError, match="torch_threads"):
        machine.threads(0)


def test_direct_module_calls_equal_the_tensordict_modules_the_loss_runs(tiny_cfg):
    """act/logits/value call the networks on tensors; the loss runs them through the TensorDict
    wrappers: the two must give the same numbers."""
    cfg, envs, learner, collector, prior = _setup(tiny_cfg)
    td = learner.obs_td(collector.obs)
    td["prior_bias"] = prior(envs) * 0.5
    with torch.no_grad():  # as act runs (with a gradient the trunk splits its first layer)
        wrapped = learner.actor.module[0](learner.common(td.clone()))
    assert torch.equal(learner.logits(td), wrapped["logits"])
    assert torch.equal(learner.value(td), learner.critic(wrapped)["state_value"])
    torch.manual_seed(3)
    acted = learner.act(td.clone())
    torch.manual_seed(3)
    dist = torch.distributions.Categorical(logits=wrapped["logits"])
    assert torch.equal(acted["action"], dist.sample())
    assert torch.equal(acted["action_log_prob"], dist.log_prob(acted["action"]))
    torch.manual_seed(4)  # and the generator is left where the distribution leaves it
    runs = [learner.act(td.clone())["action"] for _ in range(3)]
    torch.manual_seed(4)
    assert all(torch.equal(a, dist.sample()) for a in runs)


def test_tanh_linear_backward_is_the_gradient():
    from llmhrl.learners.actor_critic import _TanhLinear1

    gen = torch.Generator().manual_seed(0)
    per_goal = torch.randn(3, 2, 5, dtype=torch.float64, generator=gen, requires_grad=True)
    which = torch.tensor([1, 0, 1, 1])
    state = torch.randn(4, 5, dtype=torch.float64, generator=gen, requires_grad=True)
    w = torch.randn(1, 5, dtype=torch.float64, generator=gen, requires_grad=True)
    b = torch.randn(1, dtype=torch.float64, generator=gen, requires_grad=True)
    f = lambda g, s, w, b: _TanhLinear1.apply(g, which, s, w, b)  # noqa: E731
    ref = torch.nn.functional.linear((per_goal[:, which] + state).tanh(), w, b).squeeze(-1)
    got = f(per_goal, state, w, b)
    assert torch.allclose(got, ref)
    weights = torch.randn(ref.shape, dtype=torch.float64, generator=gen)
    params = (per_goal, state, w, b)
    for g_got, g_ref in zip(torch.autograd.grad((got * weights).sum(), params),
                            torch.autograd.grad((ref * weights).sum(), params)):
        assert torch.allclose(g_got, g_ref, rtol=1e-10, atol=1e-12)
    # the backward reuses its buffer: a second backward through the same graph is refused
    out = f(per_goal, state, w, b).sum()
    out.backward(retain_graph=True)
    with pytest.raises(RuntimeError, match="modified by an inplace operation"):
        out.backward()


def test_train_device_setting(tiny_cfg):
    from llmhrl.runner.build import ConfigError, check

    cfg = tiny_cfg("train.device=cpu")
    learner = build.learner(cfg, build.option_env(cfg))
    assert learner.device == torch.device("cpu")
    assert all(p.device.type == "cpu" for p in learner.params)
    auto = build.learner(tiny_cfg("train.device=auto"), build.option_env(cfg))
    assert auto.device.type == ("cuda" if torch.cuda.is_available() else "cpu")
    with pytest.raises(ConfigError, match="train.device must be auto, cpu or cuda"):
        check(tiny_cfg("train.device=tpu"))
    if not torch.cuda.is_available():
        with pytest.raises(ConfigError, match="train.device=cuda but torch sees no GPU; use train.device=auto"):
            check(tiny_cfg("train.device=cuda"))


def test_fast_embedding_backward_sums_like_index_add():
    from llmhrl.learners.actor_critic import FastEmbedding

    torch.manual_seed(0)
    emb = FastEmbedding(198, 8)
    x = torch.randint(0, 198, (512, 13, 13))
    grad = torch.randn(512, 13, 13, 8)
    (g,) = torch.autograd.grad(emb(x), [emb.weight], grad)
    expected = torch.zeros(198, 8).index_add_(0, x.reshape(-1), grad.reshape(-1, 8))
    assert torch.equal(g, expected)


def test_goal_cache_gives_the_uncached_logits_and_empties_when_parameters_change(tiny_cfg):
    """Collection keeps each goal's part of the skill head between steps: the same logits bit for
    bit as computing it anew, whichever other goals a batch holds; an optimizer step or a loaded
    state empties the cache, so a changed policy is never scored with a stale part."""
    from llmhrl.learners.actor_critic import PolicyNet
    from llmhrl.learners.ppo import PPOConfig

    torch.manual_seed(0)
    cfg = PPOConfig(hidden=32, head_hidden=16, word_dim=8)
    tokens = np.random.RandomState(0).randint(0, 20, (7, 3))
    net = PolicyNet({"goal_tokens": ((10,), 20)}, 7, cfg, tokens, vocab_size=20)
    torch.nn.init.normal_(net.head[-1].weight)
    goals = torch.randint(0, 20, (9, 10))
    cache: dict = {}
    rng = np.random.RandomState(1)
    with torch.no_grad():
        for _ in range(12):  # batches of 1-16 states over changing subsets of the goals
            b = int(rng.randint(1, 17))
            text = goals[torch.as_tensor(rng.randint(0, int(rng.randint(1, 10)), b))]
            h, bias = torch.randn(b, 32), torch.randn(b, 7)
            assert torch.equal(net(h, text, bias, cache), net(h, text, bias))
            h2 = torch.randn(b, 32)  # the next step: the same goals (kept), other states
            assert torch.equal(net(h2, text, bias, cache), net(h2, text, bias))
    assert 0 < sum(isinstance(k, bytes) for k in cache) <= 9  # one [A, H] slice per goal

    cfg_, envs, learner, collector, prior = _setup(tiny_cfg)
    batch = collector.collect(8, prior, lam=0.5)
    assert learner._cache
    learner.advantages(batch, learner.value(learner.obs_td(collector.obs)))
    state = {k: (v if k == "optim" else {n: t.clone() for n, t in v.items()}) for k, v in learner.state_dict().items()}
    learner.update(batch, torch.Generator().manual_seed(0))
    assert not learner._cache  # emptied by the optimizer's steps
    td = learner.obs_td(collector.obs)
    td["prior_bias"] = prior(envs) * 0.5
    torch.manual_seed(5)
    acted = learner.act(td.clone())
    # act normalizes as logits - logsumexp; torch.log_softmax can differ from that in the last
    # bit on some CPUs (4.8e-7 on an AMD EPYC), so the cached logits are compared the same way
    plain = learner.logits(td)
    assert learner._cache and torch.equal(
        acted["action_log_prob"],
        (plain - plain.logsumexp(-1, keepdim=True)).gather(-1, acted["action"][:, None]).squeeze(-1))
    learner.load_state_dict(state)  # back to the parameters before the update
    assert not learner._cache


@pytest.mark.parametrize("skill_head", [True, False])
def test_loss_terms_are_clip_ppo_loss_bit_for_bit(tiny_cfg, skill_head):
    """The update's loss (computed on the tensors) gives TorchRL's ClipPPOLoss terms and, from
    their sum, the same clipped gradients bit for bit: on fresh data (ratio 1) and after steps that
    move the policy far enough for the clipping to act. With the networks run once per distinct
    observation of the minibatch (``dedupe``, the default), the same terms and gradients up to
    float summation order."""
    cfg, envs, learner, collector, prior = _setup(tiny_cfg)
    if not skill_head:
        cfg = tiny_cfg("prior=simulated", "learner.skill_head=false")
        learner = build.learner(cfg, envs[0])
        collector = Collector(envs, learner, envs[0].n_actions, seed=0)
    batch = collector.collect(16, prior, lam=0.7)
    learner.advantages(batch, learner.value(learner.obs_td(collector.obs)))
    flat = batch.reshape(-1).select(*learner.loss_keys)
    for group in learner.optim.param_groups:
        group["lr"] = 0.02  # large steps: the ratios leave the clip range
    gen = torch.Generator().manual_seed(0)
    clipped, repeats = [], 0
    terms = ("loss_objective", "loss_critic", "loss_entropy", "entropy", "clip_fraction", "kl_approx")
    for step in range(6):
        mb = flat[torch.randperm(flat.batch_size[0], generator=gen)[:32]]
        ref = learner.backward(mb, learner.loss_td)  # through ClipPPOLoss
        ref_grads = [p.grad.clone() for p in learner.params]
        learner.dedupe = False
        out = learner.backward({k: mb[k] for k in learner.loss_keys})  # every row through the networks
        for k in terms:
            assert torch.equal(out[k].reshape(()), ref[k].reshape(())), (step, k)
        assert all(torch.equal(p.grad, g) for p, g in zip(learner.params, ref_grads)), step
        learner.dedupe = True
        out = learner.backward({k: mb[k] for k in learner.loss_keys})  # what update() runs
        repeats += learner._distinct([mb[k] for k in learner.obs_keys]) is not None
        for k in terms:
            torch.testing.assert_close(out[k].reshape(()), ref[k].reshape(()), rtol=1e-5, atol=1e-6)
        for p, g in zip(learner.params, ref_grads):
            torch.testing.assert_close(p.grad, g, rtol=1e-4, atol=1e-6)
        clipped.append(float(ref["clip_fraction"]))
        learner.optim.step()
    assert clipped[0] == 0.0 and max(clipped) > 0.0
    assert repeats  # minibatches with repeated observations took the distinct rows' path


def test_sampling_draws_what_multinomial_draws():
    """The actor's draw is torch.multinomial(probs, 1, True) (what Categorical samples): the same
    actions from the same generator state; invalid probabilities raise."""
    from llmhrl.learners.actor_critic import sample_categorical

    probs = torch.softmax(torch.randn(64, 55) * 3, -1)
    for seed in range(5):
        torch.manual_seed(seed)
        ref = torch.multinomial(probs, 1, True)
        torch.manual_seed(seed)
        assert torch.equal(sample_categorical(probs), ref)
    bad = probs.clone()
    bad[3, 2] = float("nan")
    with pytest.raises(ValueError, match="NaN"):
        sample_categorical(bad)
