"""Common-sense priors from language (paper Sec. 3.2).

For each skill the provider answers "Goal: <l_goal_inst>. So far: <l_traj>. Should I <l_skill>?";
the answers form ``F``, and the high-level policy is biased by ``p_CS = log_softmax(F)``.
Providers: ``minilm`` (an offline sentence-embedding language model, the default) and
``simulated`` (NOT a language model: the task's oracle plan with a configurable error rate).
"""

from llmhrl.priors.base import PriorProvider, PriorQuery, p_cs

__all__ = ["PriorProvider", "PriorQuery", "p_cs"]
