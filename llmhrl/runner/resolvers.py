"""OmegaConf resolvers used by the config files (registered on import of the runner)."""

from __future__ import annotations

from omegaconf import OmegaConf


def prior_tag(name: str, error_rate=None, use_prior=True) -> str:
    """A directory name for the prior of a run: ``none`` when the method builds no prior, the
    simulated prior with its error rate (``simulated0.1``), otherwise the prior's name."""
    if use_prior in (False, "False", "false"):
        return "none"
    if error_rate is not None and str(error_rate) not in ("None", "null"):
        return f"{name}{error_rate}"
    return str(name)


def register() -> None:
    if not OmegaConf.has_resolver("prior_tag"):
        OmegaConf.register_new_resolver("prior_tag", prior_tag)


register()
