"""Learning smoke test: llmxhrl with the default offline prior learns UnlockReach, seeded."""

import pytest

from llmhrl.runner.train import train


@pytest.mark.slow
def test_llmxhrl_learns_unlock_reach(tiny_cfg, tmp_path):
    cfg = tiny_cfg("task=unlock_reach", "method=llmxhrl", "train.env_steps=100000",
                   "learner.num_envs=16", "learner.rollout_len=32", "learner.minibatch_size=256",
                   "learner.epochs=4", "eval.episodes=50", "seed=0")
    result = train(cfg, tmp_path)
    assert result["success_rate"] >= 0.6, result
