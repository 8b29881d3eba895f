"""The IMPALA-style learner: V-trace against a plain loop, the prior bias in mu, actor processes."""

import json

import numpy as np
import pytest
import torch

from llmhrl.learners.impala import vtrace
from tests.conftest import crash_on
from llmhrl.runner import build
from llmhrl.runner.train import train


def vtrace_reference(gamma, log_pi, log_mu, v, nv, r, done, term, rho_bar, c_bar):
    """IMPALA's definition, one env and one step at a time:
    v_s = V(x_s) + delta_s + gamma_s c_s (v_{s+1} - V(x_{s+1})), the trace cut at episode ends;
    advantage_s = rho_s (r_s + gamma_s v_{s+1} - V(x_s)), where v_{s+1} is the next state's
    value at an episode end (the bootstrap of a truncation, 0 after termination)."""
    T, N = r.shape
    vs, adv = np.zeros((T, N)), np.zeros((T, N))
    for n in range(N):
        acc = 0.0  # v_{s+1} - V(x_{s+1})
        for s in reversed(range(T)):
            ratio = np.exp(log_pi[s, n] - log_mu[s, n])
            rho, c = min(rho_bar, ratio), min(c_bar, ratio)
            g_term = gamma[s, n] * (1 - term[s, n])
            if done[s, n] or s == T - 1:
                acc = 0.0
            delta = rho * (r[s, n] + g_term * nv[s, n] - v[s, n])
            acc = delta + gamma[s, n] * (1 - done[s, n]) * c * acc
            vs[s, n] = v[s, n] + acc
        for s in range(T):
            ratio = np.exp(log_pi[s, n] - log_mu[s, n])
            nxt = nv[s, n] if done[s, n] or s == T - 1 else vs[s + 1, n]
            adv[s, n] = min(rho_bar, ratio) * (r[s, n] + gamma[s, n] * (1 - term[s, n]) * nxt - v[s, n])
    return vs, adv


def test_vtrace_matches_the_plain_loop():
    rng = np.random.default_rng(0)
    T, N = 9, 4
    durations = rng.integers(1, 20, (T, N))
    gamma = 0.99 ** durations  # the SMDP discount of each option
    log_mu = np.log(rng.uniform(0.05, 1, (T, N)))
    log_pi = log_mu + rng.normal(0, 0.7, (T, N))  # off-policy: ratios above and below 1
    v, nv, r = rng.normal(size=(T, N)), rng.normal(size=(T, N)), rng.uniform(0, 1, (T, N))
    done = rng.uniform(size=(T, N)) < 0.25
    term = done & (rng.uniform(size=(T, N)) < 0.6)  # the other episode ends are truncations
    want_vs, want_adv = vtrace_reference(gamma, log_pi, log_mu, v, nv, r, done, term, 1.0, 0.9)
    t = lambda x, dt=torch.float32: torch.as_tensor(x, dtype=dt).unsqueeze(-1)  # noqa: E731
    vs, adv, rho = vtrace(t(gamma), t(log_pi), t(log_mu), t(v), t(nv), t(r), t(done, torch.bool),
                          t(term, torch.bool), 1.0, 0.9)
    np.testing.assert_allclose(vs.squeeze(-1).numpy(), want_vs, atol=1e-5)
    np.testing.assert_allclose(adv.squeeze(-1).numpy(), want_adv, atol=1e-5)
    np.testing.assert_allclose(rho.squeeze(-1).numpy(), np.exp(log_pi - log_mu), rtol=1e-5)


def test_prior_bias_is_in_mu_so_fresh_data_has_rho_one(tiny_cfg):
    """The actor samples from pi(s) + lambda * p_CS and stores that log-probability; the learner
    recomputes it with the stored bias, so before any update rho is exactly 1."""
    cfg = tiny_cfg("learner=impala", "prior=simulated")
    envs = [build.option_env(cfg) for _ in range(3)]
    learner = build.learner(cfg, envs[0])
    from llmhrl.learners.rollout import Collector

    prior_fn = build.prior_fn(build.prior_provider(cfg), envs[0].library.descriptions)
    batch = Collector(envs, learner, envs[0].n_actions, seed=0).collect(6, prior_fn, 1.0)
    assert batch["prior_bias"].abs().sum() > 0
    learner.advantages(batch, torch.zeros(3, 1))
    np.testing.assert_allclose(batch["rho"].numpy(), 1.0, atol=1e-5)
    # without the bias the learner's pi would differ from mu: the bias matters
    logp = torch.log_softmax(learner.logits(batch.reshape(-1).set("prior_bias", torch.zeros(18, envs[0].n_actions))), -1)
    lp = logp.gather(-1, batch["action"].reshape(-1, 1)).squeeze(-1)
    assert not torch.allclose(lp, batch["action_log_prob"].reshape(-1), atol=1e-3)


def test_a_truncation_ends_the_episode_without_the_bootstrap(tiny_cfg):
    """learner.bootstrap_truncated=false: V-trace's target at a truncation is its reward alone,
    as at a termination; with the bootstrap it adds the next state's discounted value."""
    cfg = tiny_cfg("learner=impala", "prior=simulated")
    envs = [build.option_env(cfg) for _ in range(2)]
    learner = build.learner(cfg, envs[0])
    from llmhrl.learners.rollout import Collector

    batch = Collector(envs, learner, envs[0].n_actions, seed=0).collect(4, None, 0.0)
    batch["reward"][:] = 0.5
    batch["done"][:] = False
    batch["terminated"][:] = False
    batch["done"][3, 0] = True  # the last step of env 0: a truncation
    batch["next_state_value"][3, 0] = 2.0
    targets = {}
    for bootstrap in (True, False):
        learner.cfg.bootstrap_truncated = bootstrap
        b = batch.clone()
        learner.advantages(b, torch.zeros(2, 1))
        targets[bootstrap] = float(b["value_target"][3, 0, 0])
    g = learner.cfg.gamma ** float(batch["duration"][3, 0])
    assert targets[False] == pytest.approx(0.5, abs=1e-5)
    assert targets[True] == pytest.approx(0.5 + g * 2.0, abs=1e-5)


def _impala(tiny_cfg, out, *extra):
    cfg = tiny_cfg("learner=impala", "learner.num_actors=2", "prior=simulated", "train.env_steps=1200",
                   "train.checkpoint_every=2", *extra)
    train(cfg, out)
    return [json.loads(line) for line in (out / "metrics.jsonl").read_text().splitlines()]


def _strip(rows):
    return [{k: v for k, v in r.items() if k != "steps_per_s"} for r in rows]


def test_impala_trains_end_to_end_and_is_deterministic(tiny_cfg, tmp_path):
    a = _impala(tiny_cfg, tmp_path / "a")
    b = _impala(tiny_cfg, tmp_path / "b")
    assert a[-1]["env_steps"] >= 1200 and "rho" in a[-1] and a[-1]["prior_queries"] > 0
    assert _strip(a) == _strip(b)  # actor timing does not change the metrics
    ev = json.loads((tmp_path / "a" / "eval.json").read_text())
    assert ev["train_prior"] == "simulated(error_rate=0.1)"


def test_impala_resumes_to_the_same_metrics(tiny_cfg, tmp_path, monkeypatch):
    """A run killed mid-way resumes from its checkpoint: the actors' collectors and the
    rollouts in flight are part of it, so the metrics equal an uninterrupted run's."""
    from llmhrl.learners.impala import ActorPool

    full = _impala(tiny_cfg, tmp_path / "full")
    undo = crash_on(monkeypatch, ActorPool, "collect", 6)
    with pytest.raises(KeyboardInterrupt):
        _impala(tiny_cfg, tmp_path / "cut")
    assert torch.load(tmp_path / "cut" / "checkpoint.pt", weights_only=False)["iteration"] == 4
    undo()
    assert _strip(_impala(tiny_cfg, tmp_path / "cut")) == _strip(full)


def _parts_that_check_where(container, mark, cwd):
    """Runs in the actor: the learner's environment and directory of now, not those of the fork
    server's start (an earlier run's); a mismatch kills the actor, and the learner says so."""
    import os

    assert (os.environ.get("LLMHRL_ACTOR_MARK"), os.getcwd()) == (mark, cwd), \
        (os.environ.get("LLMHRL_ACTOR_MARK"), os.getcwd())
    return build.actor_parts(container)


def test_actors_start_in_the_learners_environment_and_directory(tiny_cfg, tmp_path, monkeypatch):
    from omegaconf import OmegaConf

    from llmhrl.learners.impala import ActorPool

    cfg = tiny_cfg("learner=impala", "learner.num_actors=1", "prior=simulated")
    container = OmegaConf.to_container(cfg, resolve=True)
    env = build.option_env(cfg)
    for k, mark in enumerate(("first", "second")):  # the second pool's actor forks from the same server
        (tmp_path / mark).mkdir()
        monkeypatch.chdir(tmp_path / mark)
        monkeypatch.setenv("LLMHRL_ACTOR_MARK", mark)
        pool = ActorPool(build.learner(cfg, env), _parts_that_check_where,
                         (container, mark, str(tmp_path / mark)), 1, k)
        try:
            assert pool.collect(8)["reward"].shape[0] == 8
        finally:
            pool.close()
    # an actor that dies while it starts is named, with what to do
    pool = ActorPool(build.learner(cfg, env), _parts_that_check_where, (container, "third", str(tmp_path)), 1, 2)
    with pytest.raises(RuntimeError, match="actor process 0 died .*rerun the same command"):
        pool.collect(8)
    pool.close()
