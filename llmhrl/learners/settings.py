"""The learners' settings, as dataclasses that import nothing heavy: the config's schemas
(:mod:`llmhrl.schema`) extend them, and the config checks read them before torch is imported.

Each field's ``metadata["check"]`` says what its value may be (``count``: a whole number >= 1;
``positive``; ``nonneg``; ``unit``: in (0, 1]; ``flag``: true or false; a tuple: one of those
values); :func:`llmhrl.schema.check_node` enforces it. conf/learner/<name>.yaml documents each.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from llmhrl.learners.discount import DISCOUNTS


def setting(default, check, **more):
    """A field with a default and what its value may be (module docstring)."""
    return field(default=default, metadata={"check": check, **more})


def discount_setting(default: str):
    """``discount``: the next value's discount after an option of k primitive steps
    (:mod:`llmhrl.learners.discount`)."""
    return setting(default, DISCOUNTS, hint="smdp discounts an option of k steps by gamma**k, decision by gamma")


@dataclass
class ActorCriticConfig:
    """What PPO and the IMPALA learner share: the actor-critic network, its optimizer and the
    discount of a high-level transition."""

    lr: float = setting(3e-4, "positive")
    num_envs: int = setting(16, "count")
    rollout_len: int = setting(32, "count")
    epochs: int = setting(4, "count")
    minibatch_size: int = setting(256, "count")
    gamma: float = setting(0.99, "unit")
    discount: str = discount_setting("decision")
    entropy_coeff: float = setting(0.01, "nonneg")
    critic_coeff: float = setting(0.5, "nonneg")
    max_grad_norm: float = setting(0.5, "positive")
    hidden: int = setting(256, "count")
    embed_dim: int = setting(8, "count")
    word_dim: int = setting(16, "count")
    head_hidden: int = setting(64, "count")
    skill_head: bool = setting(True, "flag")
    bootstrap_truncated: bool = setting(True, "flag")


@dataclass
class PPOConfig(ActorCriticConfig):
    """PPO: GAE advantages and the clipped ratio."""

    gae_lambda: float = setting(0.95, "unit")
    clip_epsilon: float = setting(0.2, "positive")


@dataclass
class ImpalaConfig(ActorCriticConfig):
    """The IMPALA learner: asynchronous actors and V-trace (no GAE, no ratio clip)."""

    num_actors: int = setting(2, "count")
    rho_thresh: float = setting(1.0, "positive")
    c_thresh: float = setting(1.0, "positive")
    minibatch_size: int = setting(64, "count")
    normalize_advantage: bool = setting(True, "flag")
    lr_decay: bool = setting(True, "flag")
    discount: str = discount_setting("smdp")


@dataclass
class QConfig:
    """Tabular Q-learning over skills."""

    alpha: float = setting(0.5, "positive")
    gamma: float = setting(0.95, "unit")
    temperature: float = setting(0.1, "positive")
    state_key: str = "state"
    discount: str = discount_setting("smdp")
