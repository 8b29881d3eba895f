"""learner.discount: per-decision discounting against TorchRL's scalar-gamma GAE and plain loops
for V-trace and the Q target; smdp stays gamma ** duration; a bad mode fails before the run."""

import numpy as np
import pytest
import torch
from torchrl.objectives.value.functional import generalized_advantage_estimate

from llmhrl.errors import UserError
from llmhrl.learners.discount import option_discount, transition_discount
from llmhrl.learners.impala import vtrace
from llmhrl.learners.qlearning import QConfig, TabularQ
from llmhrl.runner import build
from llmhrl.learners.rollout import Collector
from tests.test_impala import vtrace_reference


def test_transition_discount_of_each_mode():
    d = torch.tensor([[1, 3], [10, 50]])
    np.testing.assert_allclose(transition_discount(0.99, d, "smdp").numpy(), 0.99 ** d.numpy(), rtol=1e-6)
    np.testing.assert_allclose(transition_discount(0.99, d, "decision").numpy(), np.full((2, 2), 0.99))
    assert transition_discount(0.9, d, "decision").dtype == torch.float32
    assert option_discount(0.9, 3, "smdp") == pytest.approx(0.729)
    assert option_discount(0.9, 3, "decision") == pytest.approx(0.9)
    with pytest.raises(ValueError, match="smdp, decision"):
        transition_discount(0.99, d, "per_step")


def _batch(tiny_cfg, discount):
    cfg = tiny_cfg("method=vanilla", f"learner.discount={discount}")
    torch.manual_seed(0)
    envs = [build.option_env(cfg) for _ in range(4)]
    learner = build.learner(cfg, envs[0])
    assert learner.cfg.discount == discount  # the config reaches the learner
    collector = Collector(envs, learner, envs[0].n_actions, seed=0)
    batch = collector.collect(8, None, lam=0.0)
    T, N = batch.batch_size
    gen = torch.Generator().manual_seed(1)
    batch["reward"] = torch.rand(T, N, generator=gen)
    batch["duration"] = torch.randint(1, 30, (T, N), generator=gen)
    batch["done"][3, 1] = batch["terminated"][3, 1] = True
    return learner, batch, learner.value(learner.obs_td(collector.obs))


def test_per_decision_gae_equals_torchrl_gae_with_a_scalar_gamma(tiny_cfg):
    learner, batch, nv = _batch(tiny_cfg, "decision")
    learner.advantages(batch, nv)
    v = batch["state_value"]
    next_v = torch.cat([v[1:], nv.unsqueeze(0)], 0)
    done = batch["done"].unsqueeze(-1)
    next_v = torch.where(done, batch["next_state_value"], next_v)
    tr = lambda x: x.transpose(0, 1)  # noqa: E731
    adv, target = generalized_advantage_estimate(
        learner.cfg.gamma, learner.cfg.gae_lambda, tr(v), tr(next_v), tr(batch["reward"].unsqueeze(-1)),
        tr(done), tr(batch["terminated"].unsqueeze(-1)), time_dim=-2)
    torch.testing.assert_close(batch["advantage"], tr(adv))
    torch.testing.assert_close(batch["value_target"], tr(target))
    # the option's length no longer enters: smdp on the same batch differs
    smdp = batch.clone()
    learner.cfg.discount = "smdp"
    learner.advantages(smdp, nv)
    assert (smdp["advantage"] - batch["advantage"]).abs().max() > 1e-3


def test_per_decision_vtrace_matches_the_plain_loop():
    rng = np.random.default_rng(3)
    T, N = 9, 4
    durations = torch.as_tensor(rng.integers(1, 20, (T, N)))
    gamma = transition_discount(0.97, durations, "decision").numpy()
    assert np.all(gamma == np.float32(0.97))
    log_mu = np.log(rng.uniform(0.05, 1, (T, N)))
    log_pi = log_mu + rng.normal(0, 0.7, (T, N))
    v, nv, r = rng.normal(size=(T, N)), rng.normal(size=(T, N)), rng.uniform(0, 1, (T, N))
    done = rng.uniform(size=(T, N)) < 0.25
    term = done & (rng.uniform(size=(T, N)) < 0.6)
    want_vs, want_adv = vtrace_reference(np.full((T, N), 0.97), log_pi, log_mu, v, nv, r, done, term, 1.0, 0.9)
    t = lambda x, dt=torch.float32: torch.as_tensor(x, dtype=dt).unsqueeze(-1)  # noqa: E731
    vs, adv, _ = vtrace(t(gamma), t(log_pi), t(log_mu), t(v), t(nv), t(r), t(done, torch.bool),
                        t(term, torch.bool), 1.0, 0.9)
    np.testing.assert_allclose(vs.squeeze(-1).numpy(), want_vs, atol=1e-5)
    np.testing.assert_allclose(adv.squeeze(-1).numpy(), want_adv, atol=1e-5)


def test_impala_learner_reads_its_discount(tiny_cfg):
    cfg = tiny_cfg("method=vanilla", "learner=impala", "learner.discount=decision")
    learner = build.learner(cfg, build.option_env(cfg))
    assert type(learner).__name__ == "ImpalaLearner" and learner.cfg.discount == "decision"


def test_per_decision_q_target_against_a_hand_computation():
    q = TabularQ(3, QConfig(alpha=0.5, gamma=0.9, discount="decision"))
    s, s2 = {"state": np.array([0, 0, 1, 2])}, {"state": np.array([1, 1, 3, 2])}
    q.values(s2)[:] = [0.2, 0.6, -1.0]
    q.values(s)[:] = [0.1, 0.0, 0.0]
    td = q.update(s, 0, reward=0.5, duration=7, next_obs=s2, terminal=False)
    # target = 0.5 + 0.9 * 0.6 = 1.04 whatever the duration; Q <- 0.1 + 0.5 * 0.94 = 0.57
    assert td == pytest.approx(0.94) and q.values(s)[0] == pytest.approx(0.57)


@pytest.mark.parametrize("learner", ["ppo", "impala", "qlearning"])
def test_an_unknown_discount_is_an_error_before_the_run(tiny_cfg, learner):
    extra = ("env=uarm", "task=swap_blocks") if learner == "qlearning" else ()
    cfg = tiny_cfg(*extra, f"learner={learner}", "learner.discount=per_step")
    with pytest.raises(UserError, match=r"learner.discount must be one of smdp, decision, got 'per_step'"):
        build.check(cfg)
