"""Keep the libraries behind the priors from flooding a run's log.

litellm logs every request at INFO through a handler of its own and again through the root
logger (Hydra's job log): 4 lines per request, thousands per run. sentence-transformers and
transformers log their model loading at INFO and draw a weight-loading bar. Their loggers are
set to WARNING unless the user asks for more: ``verbose=True`` (``prior.verbose=true``), or a
level set for a logger beforehand (a Hydra override such as
``hydra.job_logging.loggers.LiteLLM.level=INFO``, or ``LITELLM_LOG``), which is left alone.
Retries and failures are reported in llmhrl's own words by the providers.
"""

from __future__ import annotations

import logging
import os

LITELLM_LOGGERS = ("LiteLLM", "LiteLLM Router", "LiteLLM Proxy", "litellm", "httpx", "httpcore", "openai")
HF_LOGGERS = ("sentence_transformers", "transformers", "huggingface_hub", "accelerate")


def quiet(names: tuple[str, ...], verbose: bool = False) -> None:
    """WARNING for each logger of ``names`` whose level nobody set (INFO if ``verbose``)."""
    for name in names:
        logger = logging.getLogger(name)
        if verbose:
            logger.setLevel(logging.INFO)
        elif logger.level == logging.NOTSET:
            logger.setLevel(logging.WARNING)


def quiet_litellm(verbose: bool = False) -> None:
    if "LITELLM_LOG" not in os.environ:
        quiet(LITELLM_LOGGERS, verbose)


def quiet_hf(verbose: bool = False) -> None:
    """Also turns off the hub's and transformers' progress bars (weight loading)."""
    if not verbose:
        os.environ.setdefault("HF_HUB_DISABLE_PROGRESS_BARS", "1")
        try:
            from transformers.utils import logging as tlog

            tlog.disable_progress_bar()
        except ImportError:  # pragma: no cover - transformers ships with the MiniLM wheel
            pass
    quiet(HF_LOGGERS, verbose)
