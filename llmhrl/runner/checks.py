"""A run's config checked before anything is built: every setting that can be wrong fails here
with a message that names the key and the fix, not hours later with a traceback."""

from __future__ import annotations

import os
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from llmhrl.devices import check_device
from llmhrl.envs import TASKS
from llmhrl.schema import ConfigError, check_node, validate



def _whole(cfg: DictConfig, key: str, least: int, hint: str = "", default=None) -> None:
    """A setting that must be a whole number of at least ``least``: an error that names it
    (``default``: the value of a config that predates the setting)."""
    value = OmegaConf.select(cfg, key, default=default)
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        raise ConfigError(f"{key} must be a whole number >= {least}, got {value!r}{hint}")


def check_learner(cfg: DictConfig, section: str = "learner", where: str | None = None) -> None:
    """A learner's settings where the config holds them outside ``learner`` (``section``:
    ``skills.pretrain.learner`` for the skills' pretraining), against its schema."""
    from llmhrl.schema import SCHEMAS, settings_of

    lcfg = OmegaConf.select(cfg, section)
    schema = SCHEMAS.get(("learner", lcfg.get("name", "ppo")))
    if schema is not None:
        check_node(lcfg, section, schema, f" ({where or 'conf/learner/' + str(lcfg.get('name')) + '.yaml'})",
                   settings_of("learner"))


def check_task(cfg: DictConfig) -> None:
    """The task exists and belongs to the config's env (``task=make_stone_pickaxe`` alone would
    otherwise pair Crafter's task with the default env's skills). A plugin that the config names
    (``task.plugin``, ``env.plugin``, ...) is imported first: it may add the task."""
    from llmhrl import registry

    registry.load_plugins(cfg)
    if cfg.task.name not in TASKS:
        raise ConfigError(f"unknown task {cfg.task.name!r}; choose one of {sorted(TASKS)}")
    if cfg.task.env != cfg.env.name:
        raise ConfigError(
            f"task={cfg.task.name} belongs to env={cfg.task.env}, not env={cfg.env.name}; "
            f"run with env={cfg.task.env}"
        )


def check(cfg: DictConfig) -> None:
    validate(cfg)  # every section with a schema: unknown keys, ranges (Hydra checked the types)
    check_task(cfg)
    if cfg.learner.name == "qlearning":
        _whole(cfg, "train.episodes", 1, ": learner=qlearning is budgeted in episodes; the uArm "
               "tasks set it, e.g. task=swap_blocks")
    else:
        _whole(cfg, "train.env_steps", 1, " (a budget in primitive environment steps)")
    try:
        check_device(OmegaConf.select(cfg, "train.device", default="auto"), "train.device")
    except ValueError as e:
        raise ConfigError(str(e)) from None
    if cfg.method.use_prior and cfg.prior.name == "none":
        raise ConfigError(f"method={cfg.method.name} needs a prior; pass e.g. prior=minilm or prior=simulated")
    if cfg.method.use_prior:
        from llmhrl import registry

        registry.get("prior", cfg.prior.name, "prior")
        answer_map(cfg)
    if cfg.learner.name != "qlearning":
        from llmhrl import registry

        registry.get("learner", cfg.learner.name, "learner")
    if cfg.method.use_prior and cfg.prior.get("preflight", False):
        check_prior_access(cfg)  # a missing key fails here, before anything is built
    if cfg.method.use_prior and cfg.prior.name == "smollm":
        from llmhrl.priors.prompts import skill_text
        from llmhrl.priors.smollm import shipped_model

        try:  # the model file, the device and the prompt variant, before anything is built
            if cfg.prior.path is None:
                shipped_model()
            elif not Path(str(cfg.prior.path)).expanduser().exists():
                raise FileNotFoundError(f"prior.path={cfg.prior.path} does not exist (a GGUF file or a "
                                        f"transformers model directory)")
            check_device(str(cfg.prior.device), "prior.device")
            skill_text(_skill_text_style(cfg))
            _shipped_file(cfg.prior.get("shipped", True), None)
        except (FileNotFoundError, ValueError) as e:
            raise ConfigError(str(e)) from None


def answer_map(cfg: DictConfig):
    """``prior.answers`` parsed (llmhrl/priors/mappings.py): soft where the prior has no such key.
    A map of P(yes) needs the prior's soft answers where it has a ``soft`` switch."""
    from llmhrl.priors.mappings import BadAnswerMap, parse

    try:
        m = parse(OmegaConf.select(cfg, "prior.answers", default="soft"))
    except BadAnswerMap as e:
        raise ConfigError(str(e)) from None
    if m.name not in ("soft", "hard") and cfg.prior.get("soft", True) is False:
        raise ConfigError(f"prior.answers={m.spec} maps the model's P(yes), but prior.soft=false makes its "
                          f"answers 0 or 1 first: set prior.soft=true")
    return m


def _skill_text_style(cfg: DictConfig) -> str:
    """prior.skill_text, else the env's prompt.skill_text, else the paper's strings."""
    return cfg.prior.get("skill_text") or OmegaConf.select(cfg, "env.prompt.skill_text", default="paper")



def _shipped_file(value, default):
    """prior.shipped: true (the answers shipped with llmhrl), false (none), or the path of a file
    (or a directory of files) written by `llmhrl prior export`."""
    if value is True or str(value).lower() == "true":
        return default
    if value in (None, False) or str(value).lower() in ("false", "none", "null", ""):
        return None
    path = Path(str(value)).expanduser()
    if not path.exists():
        raise FileNotFoundError(f"prior.shipped={value} does not exist; pass true (the answers shipped with "
                                f"llmhrl), false, or a file written by `llmhrl prior export FILE.jsonl.gz`")
    return path



def check_prior_access(cfg: DictConfig) -> None:
    """Fail before training when a language-model prior cannot be reached: a missing API key
    names the variable to set; an unreachable local server names the address."""
    p = cfg.prior
    if p.name not in ("openai", "litellm", "local"):
        return
    if OmegaConf.is_missing(p, "model"):
        raise ConfigError(f"prior={p.name} needs a model: add prior.model=NAME")
    if p.api_key_env:
        if not os.environ.get(p.api_key_env):
            raise ConfigError(
                f"prior={p.name} needs an API key: export {p.api_key_env}=... (keys are read from "
                f"the environment only), or use prior=local / prior=replay / prior=minilm")
    elif p.name == "litellm":
        from llmhrl.priors.llm import _litellm

        env = _litellm().validate_environment(model=str(p.model))
        if not env.get("keys_in_environment", True):
            raise ConfigError(f"prior=litellm model {p.model} needs {', '.join(env['missing_keys'])} "
                              f"in the environment")
    if p.name == "local":
        import urllib.error
        import urllib.request

        url = str(p.api_base).rstrip("/") + "/models"
        try:
            urllib.request.urlopen(url, timeout=min(10.0, float(p.timeout))).close()
        except urllib.error.HTTPError:
            pass  # the server answers (some servers have no /models): good enough
        except (urllib.error.URLError, OSError) as e:
            raise ConfigError(
                f"prior=local cannot reach {p.api_base} ({getattr(e, 'reason', e)}): start the "
                f"server or fix prior.api_base; prior.preflight=false skips this check "
                f"(e.g. when the cache already holds every answer)") from None


