"""A run's config checked before anything is built: every setting that can be wrong fails here
with a message that names the key and the fix, not hours later with a traceback."""

from __future__ import annotations

import os
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from llmhrl.devices import check_device
from llmhrl.envs import TASKS
from llmhrl.errors import UserError
from llmhrl.learners.discount import DISCOUNTS


class ConfigError(UserError, ValueError):
    """A config that cannot run; the message names the problem and the fix."""



def _whole(cfg: DictConfig, key: str, least: int, hint: str = "", default=None) -> None:
    """A setting that must be a whole number of at least ``least``: an error that names it
    (``default``: the value of a config that predates the setting)."""
    value = OmegaConf.select(cfg, key, default=default)
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        raise ConfigError(f"{key} must be a whole number >= {least}, got {value!r}{hint}")


# settings read as true/false: a string there ("maybe") is truthy in Python and silently chose one
_FLAGS = ("train.progress", "train.force", "eval.greedy", "env.time_obs", "method.use_prior",
          "method.learns", "skills.sample")


def _flag(cfg: DictConfig, key: str) -> None:
    value = OmegaConf.select(cfg, key, default=None)
    if value is not None and not isinstance(value, bool):
        raise ConfigError(f"{key} must be true or false, got {value!r}")


def _number(cfg: DictConfig, key: str, least: float | None = None, hint: str = "") -> None:
    value = OmegaConf.select(cfg, key, default=None)
    if value is None:
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (least is not None and value < least):
        want = "a number" + (f" >= {least:g}" if least is not None else "")
        raise ConfigError(f"{key} must be {want}, got {value!r}{hint}")


def _known_sections(cfg: DictConfig) -> None:
    """``train`` and ``eval`` hold exactly the settings of conf/config.yaml: a key added to them
    (``+eval.evry=5``, as Hydra suggests for a mistyped one) would be read by nothing, and the
    run would train the defaults."""
    import difflib

    from llmhrl.runner.conf import CONF_DIR

    base = OmegaConf.load(Path(CONF_DIR) / "config.yaml")
    for section in ("train", "eval"):
        known = set(base[section])
        for key in set(cfg.get(section) or {}) - known:
            near = difflib.get_close_matches(key, sorted(known), n=2, cutoff=0.6)
            raise ConfigError(f"{section}.{key} is not a setting of {section}"
                              + (f"; did you mean {' or '.join(f'{section}.{n}' for n in near)}?" if near else "")
                              + f" (its settings: {', '.join(sorted(known))})")


# what each learner setting may be (conf/learner/*.yaml): a wrong value is an error that names
# it before anything is built, not a ZeroDivisionError or IndexError from deep in collection
_LEARNER_COUNTS = ("num_envs", "rollout_len", "epochs", "minibatch_size", "hidden", "embed_dim",
                   "word_dim", "head_hidden", "num_actors")
_LEARNER_POSITIVE = ("lr", "alpha", "temperature", "clip_epsilon", "max_grad_norm", "rho_thresh",
                     "c_thresh")
_LEARNER_NONNEGATIVE = ("entropy_coeff", "critic_coeff")
_LEARNER_UNIT = ("gamma", "gae_lambda")  # in (0, 1]
_LEARNER_FLAGS = ("skill_head", "bootstrap_truncated", "normalize_advantage", "lr_decay")


def check_learner(cfg: DictConfig, section: str = "learner", where: str | None = None) -> None:
    """The learner's settings that the config has (``section``: ``skills.pretrain.learner`` for
    the skills' pretraining), each within what it can be."""
    lcfg = OmegaConf.select(cfg, section)
    where = where or f"conf/learner/{lcfg.get('name')}.yaml"
    for key in _LEARNER_COUNTS:
        if key in lcfg:
            _whole(cfg, f"{section}.{key}", 1)
    for key in (*_LEARNER_POSITIVE, *_LEARNER_NONNEGATIVE, *_LEARNER_UNIT):
        if key not in lcfg:
            continue
        value = lcfg[key]
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if key in _LEARNER_UNIT:
            ok, want = number and 0 < value <= 1, "a number in (0, 1]"
        elif key in _LEARNER_POSITIVE:
            ok, want = number and value > 0, "a number > 0"
        else:
            ok, want = number and value >= 0, "a number >= 0"
        if not ok:
            raise ConfigError(f"{section}.{key} must be {want}, got {value!r} ({where})")
    for key in _LEARNER_FLAGS:
        _flag(cfg, f"{section}.{key}")
    if "discount" in lcfg and lcfg.discount not in DISCOUNTS:
        raise ConfigError(f"{section}.discount must be one of {', '.join(DISCOUNTS)}, got "
                          f"{lcfg.discount!r} ({where}: smdp discounts an option of k steps by "
                          "gamma**k, decision by gamma)")


def check_settings(cfg: DictConfig) -> None:
    """The run's other scalar settings, each within what it can be: a skill budget or an episode
    length of 0 trained episodes that end at once, a string where a flag belongs chose true, and a
    checkpoint interval of 0 or a non-numeric shaping reward crashed at the first iteration."""
    for key in _FLAGS:
        _flag(cfg, key)
    _whole(cfg, "env.skill_budget", 1, " (primitive steps a skill may take)")
    _whole(cfg, "env.max_decisions", 1, " (high-level decisions per episode)")
    if OmegaConf.select(cfg, "task.max_decisions", default=None) is not None:
        _whole(cfg, "task.max_decisions", 1, " (high-level decisions per episode)")
    _whole(cfg, "train.checkpoint_every", 1, " (iterations between checkpoints)", 5)
    _number(cfg, "train.checkpoint_interval_s", 0, " (seconds between checkpoints; 0: every checkpoint_every)")
    _number(cfg, "method.shaping_reward", None, f" (conf/method/{cfg.method.name}.yaml)")
    if cfg.method.use_prior:
        from llmhrl.priors.llm import PROMPT_MODES

        mode = OmegaConf.select(cfg, "prior.mode", default=None)
        if mode is not None and mode not in PROMPT_MODES:
            raise ConfigError(f"prior.mode must be per_skill (one question per skill, the paper's) or "
                              f"batched (one request per decision), got {mode!r}")
        if cfg.prior.name == "minilm":
            _whole(cfg, "prior.done_rank", 1, " (conf/prior/minilm.yaml)")
            _number(cfg, "prior.constraint_threshold", None, " (conf/prior/minilm.yaml)")
            _number(cfg, "prior.yes_margin", 0, " (conf/prior/minilm.yaml)")
    if OmegaConf.select(cfg, "logger.name", default=None) == "wandb":
        from llmhrl.runner.loggers import WANDB_MODES

        mode = OmegaConf.select(cfg, "logger.mode", default="auto")
        if mode not in WANDB_MODES:
            raise ConfigError(f"logger.mode must be one of {', '.join(WANDB_MODES)}, got {mode!r}")
    if OmegaConf.select(cfg, "skills.name", default="planner") == "learned":
        escape = OmegaConf.select(cfg, "skills.escape", default=None)
        if escape is not None:
            _whole(cfg, "skills.escape", 1, " (returns to a pose before the skill samples hotter; null: off)")


def check_method(cfg: DictConfig) -> None:
    """The method's lambda schedule, and the simulated prior's error rate, within what they can be
    (they were first read at the first decision, with a traceback)."""
    from llmhrl.learners.schedules import LAMBDA_KINDS

    sched = cfg.method.get("lambda_schedule")
    where = f"(conf/method/{cfg.method.name}.yaml)"
    if not isinstance(sched, DictConfig):
        raise ConfigError(f"method.lambda_schedule must be a mapping (kind, start, end, end_frac), got "
                          f"{sched!r}: set its kind with method.lambda_schedule.kind=..., one of "
                          f"{', '.join(LAMBDA_KINDS)} {where}")
    unknown = sorted(set(sched) - {"kind", "start", "end", "end_frac"})
    if unknown:
        raise ConfigError(f"method.lambda_schedule has no setting {', '.join(unknown)}; its settings are "
                          f"kind, start, end, end_frac {where}")
    if sched.get("kind", "linear") not in LAMBDA_KINDS:
        raise ConfigError(f"method.lambda_schedule.kind must be one of {', '.join(LAMBDA_KINDS)}, got "
                          f"{sched.kind!r} {where}")
    for key in ("start", "end", "end_frac"):
        value = sched.get(key)
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))):
            raise ConfigError(f"method.lambda_schedule.{key} must be a number, got {value!r} {where}")
    if not 0 <= float(sched.get("end_frac", 0.8)) <= 1:
        raise ConfigError(f"method.lambda_schedule.end_frac must be in [0, 1] (the fraction of the budget "
                          f"at which lambda reaches its end), got {sched.end_frac} {where}")
    if cfg.method.use_prior and cfg.prior.name == "simulated":
        from llmhrl.priors.simulated import check_error_rate

        try:
            check_error_rate(cfg.prior.get("error_rate"))
        except ValueError as e:
            raise ConfigError(str(e)) from None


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
    _known_sections(cfg)
    _whole(cfg, "seed", 0)
    _whole(cfg, "eval.episodes", 1, " (the final evaluation's layouts: its eval.json is what marks "
           "a run finished)")
    _whole(cfg, "eval.batch", 1, " (episodes evaluated side by side)", 16)
    _whole(cfg, "eval.every", 0, " (primitive steps between evaluations during training; 0: none)", 0)
    _whole(cfg, "eval.every_episodes", 1, "", 20)
    check_task(cfg)
    check_learner(cfg)
    check_method(cfg)
    check_settings(cfg)
    if cfg.learner.name == "qlearning":
        _whole(cfg, "train.episodes", 1, ": learner=qlearning is budgeted in episodes; the uArm "
               "tasks set it, e.g. task=swap_blocks")
    else:
        _whole(cfg, "train.env_steps", 1, " (a budget in primitive environment steps)")
    try:
        check_device(OmegaConf.select(cfg, "train.device", default="auto"), "train.device")
    except ValueError as e:
        raise ConfigError(str(e)) from None
    if cfg.method.get("policy", "learned") not in ("learned", "oracle", "saycan"):
        raise ConfigError(f"method.policy must be learned, oracle or saycan, got {cfg.method.policy!r}")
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


