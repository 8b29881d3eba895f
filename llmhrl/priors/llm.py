"""Priors from real language models: OpenAI, any litellm provider, a local OpenAI-compatible
server, or a replay of recorded answers.

One class, :class:`LLMPrior`, renders the paper's prompts, sends them through a client, parses
the answers and counts everything; the clients differ only in where a response comes from:

- :class:`LiteLLMClient`: ``litellm.completion`` (``openai``, ``litellm`` and ``local`` priors),
  with bounded retries on timeouts, 429, 5xx and refused connections;
- :class:`ReplayClient`: never contacts a server; the ``replay`` prior reads recorded requests
  (an exported JSONL file or a cache directory) as its cache (:class:`RecordStore`), so a
  prompt the recording lacks reaches the client, which stops the run with a clear message.

Every request goes through the shared :class:`~llmhrl.priors.cache.ResponseCache` (when enabled)
under a cross-process lock, so parallel jobs of a sweep send each distinct request once.

Modes: ``per_skill`` asks one question per skill (the paper); ``batched`` asks about all skills
of a decision in one request and falls back to per-skill questions when the reply does not
parse. ``soft`` uses the first answer token's log-probabilities, ``F = P(yes)``, where the
provider returns them (per-skill mode only), and says so when it does not.
"""

from __future__ import annotations

import contextlib
import logging
import os
import threading
import time
from collections.abc import Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from llmhrl.errors import UserError
from llmhrl.priors.answers import parse_batched, parse_yes_no, soft_yes
from llmhrl.priors.base import PriorProvider, PriorQuery
from llmhrl.priors.cache import ResponseCache, request_key
from llmhrl.priors.logs import quiet_litellm
from llmhrl.priors.prompts import TEMPLATE_VERSION, PromptSet

log = logging.getLogger("llmhrl.prior")

# per_skill: one question per skill, the paper's; batched: one request per decision
PROMPT_MODES = ("per_skill", "batched")


class PriorUnavailable(UserError, RuntimeError):
    """The prior could not answer (retries exhausted, bad key, unknown prompt in a replay)."""


def _litellm(verbose: bool = False):
    """Import litellm without network access at import time (its price map is bundled), with
    its logging at WARNING unless ``verbose`` (:mod:`llmhrl.priors.logs`)."""
    os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    import litellm

    litellm.suppress_debug_info = True
    litellm.drop_params = True  # a provider that lacks an option (logprobs) drops it; soft says so
    quiet_litellm(verbose)
    return litellm


class LiteLLMClient:
    """Sends one chat-completions request per prompt through litellm."""

    def __init__(self, model: str, api_base: str | None = None, api_key_env: str | None = None,
                 dummy_key: str | None = None, timeout: float = 30.0, retries: int = 4,
                 backoff: float = 1.0, max_backoff: float = 30.0, verbose: bool = False):
        self.model, self.api_base = model, api_base
        self.verbose = bool(verbose)
        self.api_key_env, self.dummy_key = api_key_env, dummy_key
        self.timeout, self.retries = float(timeout), int(retries)
        self.backoff, self.max_backoff = float(backoff), float(max_backoff)
        self.retried = 0  # requests re-sent after a transient failure
        self._lock = threading.Lock()

    def _api_key(self) -> str | None:
        if self.api_key_env:  # read at call time, never stored on the object or in a config
            return os.environ.get(self.api_key_env)
        return self.dummy_key

    def complete(self, prompt: str, params: dict) -> dict:
        litellm = _litellm(self.verbose)
        transient = (litellm.RateLimitError, litellm.Timeout, litellm.APIConnectionError,
                     litellm.InternalServerError, litellm.ServiceUnavailableError,
                     litellm.BadGatewayError)
        last: Exception | None = None
        for attempt in range(self.retries + 1):
            try:
                resp = litellm.completion(
                    model=self.model, messages=[{"role": "user", "content": prompt}],
                    api_base=self.api_base, api_key=self._api_key(), timeout=self.timeout,
                    num_retries=0, **params,
                )
                return _response_record(litellm, resp)
            except litellm.AuthenticationError as e:
                raise PriorUnavailable(
                    f"{self.model}: authentication failed ({type(e).__name__}); check "
                    f"{self.api_key_env or 'the API key'}") from None
            except transient as e:
                last = e
            except litellm.APIError as e:
                if getattr(e, "status_code", 0) and int(e.status_code) < 500:
                    raise PriorUnavailable(f"{self.model}: request rejected: {_short(e)}") from None
                last = e
            if attempt < self.retries:
                with self._lock:
                    self.retried += 1
                wait = min(self.max_backoff, self.backoff * 2**attempt)
                log.warning("prior %s: request failed (%s: %s); retry %d of %d in %.1f s", self.model,
                            type(last).__name__, _short(last, 120), attempt + 1, self.retries, wait)
                time.sleep(wait)
        where = f" at {self.api_base}" if self.api_base else ""
        raise PriorUnavailable(
            f"{self.model}{where} failed {self.retries + 1} times; last error: "
            f"{type(last).__name__}: {_short(last)}")


def _short(e: Exception | None, n: int = 300) -> str:
    text = " ".join(str(e).split())
    return text if len(text) <= n else text[:n] + "..."


def _response_record(litellm, resp) -> dict:
    choice = resp.choices[0]
    text = choice.message.content or ""
    top = None
    lp = getattr(choice, "logprobs", None)
    content = getattr(lp, "content", None) if lp is not None else None
    if content is None and isinstance(lp, dict):
        content = lp.get("content")
    if content:
        first = content[0]
        entries = first.get("top_logprobs") if isinstance(first, dict) else getattr(first, "top_logprobs", None)
        if entries:
            top = [{"token": e["token"] if isinstance(e, dict) else e.token,
                    "logprob": float(e["logprob"] if isinstance(e, dict) else e.logprob)} for e in entries]
    usage = getattr(resp, "usage", None)
    try:
        cost = float(litellm.completion_cost(completion_response=resp))
    except Exception:  # unknown price (local models): counted as 0
        cost = 0.0
    return {"text": text, "top_logprobs": top,
            "prompt_tokens": int(getattr(usage, "prompt_tokens", 0) or 0),
            "completion_tokens": int(getattr(usage, "completion_tokens", 0) or 0),
            "cost": cost}


class RecordStore:
    """Recorded requests (an exported JSONL file or a cache directory) as a read-only cache:
    what the ``replay`` prior answers from."""

    def __init__(self, records: Iterable[dict]):
        self.by_key = {r["key"]: r for r in records}

    def get(self, key: str) -> dict | None:
        return self.by_key.get(key)

    def __contains__(self, key: str) -> bool:
        return key in self.by_key

    def lock(self, key: str):
        return contextlib.nullcontext()

    def set(self, key: str, record: dict) -> None:  # pragma: no cover - the client never answers
        raise RuntimeError("a replay records nothing")


class ReplayClient:
    """The client of a replay: it never contacts a server, so a request the recording lacks
    stops the run with a message that says how to record it."""

    retried = 0

    def __init__(self, source: str):
        self.source = source

    def complete(self, prompt: str, params: dict) -> dict:
        raise PriorUnavailable(
            f"replay: {self.source} has no answer for this prompt (mode, soft or template "
            f"may differ from the recording; fill it with `llmhrl prior warm` on the "
            f"recording prior and export again):\n{prompt[-400:]}")


class LLMPrior(PriorProvider):
    """The paper's prior, asked of a language model through a client (see module doc)."""

    counts_requests = True

    def __init__(self, name: str, identity: dict, client, prompts: PromptSet,
                 cache: ResponseCache | None = None, mode: str = "per_skill", soft: bool = False,
                 unparsed_value: float = 0.0, on_failure: str = "stop", max_tokens: int = 3,
                 batched_max_tokens: int = 512, temperature: float = 0.0, concurrency: int = 4):
        super().__init__()
        if mode not in PROMPT_MODES:
            raise ValueError(f"prior.mode must be {' or '.join(PROMPT_MODES)}, got {mode!r}")
        if on_failure not in ("stop", "skip"):
            raise ValueError(f"prior.on_failure must be stop or skip, got {on_failure!r}")
        self.name, self.identity, self.client, self.prompts = name, identity, client, prompts
        self.cache, self.mode, self.soft = cache, mode, bool(soft)
        self.unparsed_value, self.on_failure = float(unparsed_value), on_failure
        self.params = {"temperature": float(temperature), "max_tokens": int(max_tokens)}
        if self.soft:
            self.params.update(logprobs=True, top_logprobs=5)
        self.batched_params = {"temperature": float(temperature), "max_tokens": int(batched_max_tokens)}
        self.concurrency = max(1, int(concurrency))
        self._lock = threading.Lock()
        self._warned: set[str] = set()
        if self.soft and self.mode == "batched":
            self._warn_once("soft-batched", "prior.soft needs per-skill questions: in batched mode "
                            "F is the parsed Yes/No; per-skill fallbacks use log-probabilities")

    # -- requests ----------------------------------------------------------------------
    def _identity(self, params: dict) -> dict:
        return {**self.identity, "params": params, "template": TEMPLATE_VERSION}

    def key(self, prompt: str, params: dict) -> str:
        """The cache key of one request of this provider."""
        return request_key(self._identity(params), prompt)

    def requests(self, goal: str, traj: str, skills: Sequence[str], state: str = "") -> list[tuple[str, dict]]:
        """The (prompt, decoding parameters) requests one decision sends first in this mode."""
        if self.mode == "batched":
            return [(self.prompts.render_batched(goal, traj, skills, state), self.batched_params)]
        return [(self.prompts.render(goal, traj, s, skills, state), self.params) for s in skills]

    def request(self, prompt: str, params: dict) -> dict:
        """One response, from the cache when it has it, else from the client (then cached)."""
        key = self.key(prompt, params)
        with self._lock:
            self.stats.calls += 1
        if self.cache is not None:
            rec = self.cache.get(key)
            if rec is None:
                with self.cache.lock(key):
                    rec = self.cache.get(key)  # another process may have asked meanwhile
                    if rec is None:
                        resp = self._live(prompt, params)
                        self.cache.set(key, {"key": key, "identity": self._identity(params),
                                             "prompt": prompt, "response": resp})
                        return resp
            with self._lock:
                self.stats.cache_hits += 1
            return rec["response"]
        return self._live(prompt, params)

    def _live(self, prompt: str, params: dict) -> dict:
        try:
            resp = self.client.complete(prompt, params)
        finally:
            with self._lock:
                self.stats.retries = self.client.retried
        with self._lock:
            self.stats.live_calls += 1
            self.stats.prompt_tokens += resp["prompt_tokens"]
            self.stats.completion_tokens += resp["completion_tokens"]
            self.stats.cost_usd += resp["cost"]
        return resp

    # -- answers -----------------------------------------------------------------------
    def _warn_once(self, tag: str, msg: str) -> None:
        if tag not in self._warned:
            self._warned.add(tag)
            log.warning(msg)

    def _unparsed(self, prompt: str, text: str) -> float:
        with self._lock:
            self.stats.unparsed += 1
        log.warning("%s: unparsed answer %r mapped to %s; prompt ends: %r", self.name, text,
                    self.unparsed_value, prompt[-200:])
        return self.unparsed_value

    def _one(self, prompt: str, params: dict) -> float:
        resp = self.request(prompt, params)
        if self.soft:
            p = soft_yes(resp.get("top_logprobs"))
            if p is not None:
                return p
            with self._lock:
                self.stats.soft_missing += 1
            self._warn_once("soft", f"prior.soft=true but {self.name} returned no usable "
                            "log-probabilities; F falls back to the parsed Yes/No answer")
        yes = parse_yes_no(resp["text"])
        return self._unparsed(prompt, resp["text"]) if yes is None else float(yes)

    def _per_skill(self, query: PriorQuery) -> np.ndarray:
        args = [(self.prompts.render(query.goal, query.traj, s, query.skills, query.state), self.params)
                for s in query.skills]
        if self.concurrency == 1:
            return np.array([self._one(*a) for a in args], dtype=np.float32)
        with ThreadPoolExecutor(self.concurrency) as pool:
            return np.array(list(pool.map(lambda a: self._one(*a), args)), dtype=np.float32)

    def _answer(self, query: PriorQuery) -> np.ndarray:
        if self.mode == "batched":
            ((prompt, params),) = self.requests(query.goal, query.traj, query.skills, query.state)
            resp = self.request(prompt, params)
            parsed = parse_batched(resp["text"], len(query.skills))
            if parsed is not None:
                return np.array(parsed, dtype=np.float32)
            with self._lock:
                self.stats.batched_fallbacks += 1
            log.warning("%s: batched answer did not parse; asking skill by skill", self.name)
        return self._per_skill(query)

    def answer(self, query: PriorQuery) -> np.ndarray:
        try:
            return super().answer(query)
        except PriorUnavailable:
            if self.on_failure == "stop":
                raise
            with self._lock:
                self.stats.skipped += 1
            # Equal answers make p_CS constant: the policy acts on pi(s) alone this decision.
            return np.zeros(len(query.skills), dtype=np.float32)
