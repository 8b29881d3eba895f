"""The prior-provider interface: questions in, ``F`` out, ``p_CS = log_softmax(F)``.

A provider answers every question of one high-level decision at once (so batched providers and
caches fit behind the same call) and keeps counters that the runner writes into the metrics.
Providers backed by remote LLMs, a shared disk cache and replay files implement the same
:meth:`PriorProvider.answer`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # torch is imported where it is used: a config check needs none of it
    import torch


@dataclass(frozen=True)
class PriorQuery:
    """One high-level decision: the goal, the trajectory so far and the skills to ask about.

    ``state`` is the env's caption of the current state ("" where the env has none, as in
    MiniGrid, whose goal and trajectory say all). ``oracle`` is the task's correct next skill;
    only the simulated prior may read it. ``done`` names the skills of ``traj`` by their
    descriptions, for providers that track progress by skill (``traj`` may be the game's words
    for what they did, as in SkillHack).
    """

    goal: str
    traj: str
    skills: tuple[str, ...]
    oracle: str | None = None
    state: str = ""
    done: tuple[str, ...] = ()


@dataclass
class PriorStats:
    """Counters reported in every run's metrics (as ``prior_<field>``)."""

    queries: int = 0  # decisions asked about
    questions: int = 0  # yes/no questions (one per skill per decision)
    memo_hits: int = 0  # decisions answered from this run's memory
    calls: int = 0  # model requests the other decisions needed
    cache_hits: int = 0  # requests answered by the disk cache or a replay file
    shipped_hits: int = 0  # requests answered by the answers shipped inside llmhrl (prior=smollm)
    live_calls: int = 0  # requests that ran the model / reached the server
    prompt_tokens: int = 0
    completion_tokens: int = 0
    cost_usd: float = 0.0
    retries: int = 0  # requests re-sent after a timeout, 429, 5xx or refused connection
    unparsed: int = 0  # answers that were neither yes nor no (mapped to prior.unparsed_value)
    soft_missing: int = 0  # soft mode without log-probabilities (parsed answer used)
    batched_fallbacks: int = 0  # batched replies that did not parse (asked per skill)
    skipped: int = 0  # decisions trained without the prior after it failed (on_failure=skip)

    def as_metrics(self) -> dict:
        # by field, so counters added since a resumed run's checkpoint was written read 0
        return {f"prior_{f.name}": getattr(self, f.name) for f in fields(self)}


def p_cs(F: np.ndarray | torch.Tensor) -> torch.Tensor:
    """The common-sense prior of the paper: ``p_CS = log_softmax(F_LLM)`` over the skills."""
    import torch

    return torch.log_softmax(torch.as_tensor(F, dtype=torch.float32), dim=-1)


class PriorProvider:
    """Answers the paper's question for each skill. Subclasses implement :meth:`_answer`.

    ``name`` appears in every metric and figure; ``is_language_model`` is False for controlled
    stand-ins such as the simulated prior, so no result can present one as an LLM's.
    """

    name = "prior"
    is_language_model = True
    needs_oracle = False
    counts_requests = False  # True where the provider counts its own model requests

    def __init__(self) -> None:
        self.stats = PriorStats()
        self._memo: dict[tuple, np.ndarray] = {}
        self.answers = None  # prior.answers (llmhrl/priors/mappings.py); None: soft, F as answered

    def set_answers(self, answers) -> None:
        """Map every decision's answers with ``answers`` (an :class:`~llmhrl.priors.mappings.
        AnswerMap`) before they are F; a map other than ``soft`` is part of the prior's name
        (``smollm(...)+topk3``), so no result shows one map's numbers under another's."""
        self.answers = None if answers is None or answers.name == "soft" else answers
        if self.answers is not None:
            self.name = f"{self.name}+{self.answers.tag}"

    def answer(self, query: PriorQuery) -> np.ndarray:
        """``F``: one answer in [0, 1] per skill (1 = "Yes")."""
        self.stats.queries += 1
        self.stats.questions += len(query.skills)
        key = (query.goal, query.traj, query.state, query.skills,
               query.oracle if self.needs_oracle else None, query.done)
        F = self._memo.get(key)
        if F is None:
            if not self.counts_requests:  # one model evaluation per decision
                self.stats.calls += 1
                self.stats.live_calls += 1
            # a model built or run here (MiniLM's first answer builds its encoder, whose layers
            # draw their initial weights) leaves torch's global generator as it was: the learner
            # samples from it, so a run's actions must not depend on whether its process had
            # already loaded the model (a sweep's second job in one worker process did)
            import torch

            with torch.random.fork_rng(devices=[]):
                F = np.asarray(self._answer(query), dtype=np.float32)
            if F.shape != (len(query.skills),):
                raise RuntimeError(f"{self.name} returned {F.shape} answers for {len(query.skills)} skills")
            if self.answers is not None:
                F = self.answers(F)
            self._memo[key] = F
        else:
            self.stats.memo_hits += 1
        return F

    def answer_many(self, queries: Sequence[PriorQuery]) -> np.ndarray:
        return np.stack([self.answer(q) for q in queries])

    def _answer(self, query: PriorQuery) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def state(self) -> dict:
        """Answers given so far and counters, saved with a run's checkpoint."""
        return {"memo": self._memo, "stats": self.stats}

    def load_state(self, state: dict) -> None:
        self._memo, self.stats = state["memo"], state["stats"]
