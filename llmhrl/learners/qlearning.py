"""Tabular Q-learning over skills with the LLM prior (paper Sec. 4.4: "a tabular Q-learning
version of the same algorithm").

The prior is mixed in exactly as in the deep learners: the behaviour policy is
``Categorical(Q(s, .) / temperature + lambda * p_CS(s))`` and lambda is annealed to 0, so the
learned table acts without the LLM (greedily, ``argmax_a Q(s, a)``, at deployment). The update
is the SMDP Q-learning rule of an option of ``k`` primitive steps,

    Q(s, a) <- Q(s, a) + alpha * (R + gamma**k * max_a' Q(s', a') * (1 - terminal) - Q(s, a)),

with ``R`` the option's discounted reward; ``learner.discount=decision`` puts ``gamma`` in place of
``gamma**k`` (one discount per decision, :mod:`llmhrl.learners.discount`). States are the env's discrete observation arrays
(the uArm's ``[arm_location, holding, red_location, green_location]``), used as table keys.
"""

from __future__ import annotations


import numpy as np

from llmhrl.learners.discount import option_discount
from llmhrl.learners.settings import QConfig  # noqa: F401  (re-exported)


class TabularQ:
    def __init__(self, n_actions: int, cfg: QConfig):
        self.n_actions, self.cfg = n_actions, cfg
        self.q: dict[tuple[int, ...], np.ndarray] = {}

    def key(self, obs: dict[str, np.ndarray]) -> tuple[int, ...]:
        return tuple(int(v) for v in np.asarray(obs[self.cfg.state_key]).ravel())

    def values(self, obs) -> np.ndarray:
        return self.q.setdefault(self.key(obs), np.zeros(self.n_actions))

    def act(self, obs, prior_bias: np.ndarray | None, rng: np.random.Generator) -> int:
        """Sample from softmax(Q / temperature + prior_bias); prior_bias = lambda * p_CS."""
        logits = self.values(obs) / self.cfg.temperature
        if prior_bias is not None:
            logits = logits + prior_bias
        p = np.exp(logits - logits.max())
        return int(rng.choice(self.n_actions, p=p / p.sum()))

    def greedy(self, obs, rng: np.random.Generator) -> int:
        """argmax_a Q(s, a), ties broken at random: the deployed policy, no prior."""
        v = self.values(obs)
        return int(rng.choice(np.flatnonzero(v >= v.max() - 1e-12)))

    def update(self, obs, action: int, reward: float, duration: int, next_obs, terminal: bool) -> float:
        """One SMDP Q-learning step; returns the TD error."""
        q = self.values(obs)
        target = reward + (0.0 if terminal else option_discount(self.cfg.gamma, duration, self.cfg.discount)
                                             * self.values(next_obs).max())
        td = target - q[action]
        q[action] += self.cfg.alpha * td
        return float(td)

    def state_dict(self) -> dict:
        return {"q": {k: v.copy() for k, v in self.q.items()}}

    def load_state_dict(self, state: dict) -> None:
        self.q = {k: v.copy() for k, v in state["q"].items()}
