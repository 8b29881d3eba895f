"""OmegaConf resolvers used by the config files (registered on import of the runner)."""

from __future__ import annotations

from omegaconf import OmegaConf


def prior_tag(name: str, error_rate=None, use_prior=True, answers=None) -> str:
    """A directory name for the prior of a run: ``none`` when the method builds no prior, the
    simulated prior with its error rate (``simulated0.1``), otherwise the prior's name; an answer
    map other than soft (``prior.answers``) follows it (``smollm-topk3``)."""
    if use_prior in (False, "False", "false"):
        return "none"
    tag = str(name)
    if error_rate is not None and str(error_rate) not in ("None", "null"):
        tag = f"{name}{error_rate}"
    if answers is not None and str(answers) not in ("None", "null", "soft"):
        from llmhrl.priors.mappings import BadAnswerMap, parse

        try:
            tag += f"-{parse(answers).tag}"
        except BadAnswerMap:  # the run's check names it; a directory name is no place to fail
            tag += f"-{answers}".replace(":", "")
    return tag


def run_variant(skills: str = "planner", learner: str = "ppo") -> str:
    """What a run's directory adds to its method for choices other than the defaults:
    ``-learned`` for the learned skills, ``-impala`` / ``-qlearning`` for another learner, so that
    ``skills=learned`` or ``learner=impala`` beside the same task, method, prior and seed get a
    directory of their own instead of another run's."""
    return "".join(f"-{v}" for v, default in ((skills, "planner"), (learner, "ppo")) if str(v) != default)


def register() -> None:
    if not OmegaConf.has_resolver("prior_tag"):
        OmegaConf.register_new_resolver("prior_tag", prior_tag)
    if not OmegaConf.has_resolver("run_variant"):
        OmegaConf.register_new_resolver("run_variant", run_variant)


register()
