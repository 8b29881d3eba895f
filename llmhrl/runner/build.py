"""Config -> built parts. Every check that can fail on bad input runs here, before training."""

from __future__ import annotations

import os
import time
from dataclasses import fields
from pathlib import Path
from typing import TYPE_CHECKING

from omegaconf import DictConfig, OmegaConf

from llmhrl.devices import check_device, resolve_device
from llmhrl.envs import TASKS, make_task
from llmhrl.errors import UserError
from llmhrl.learners.discount import DISCOUNTS
from llmhrl.priors.base import PriorProvider, PriorQuery, p_cs
from llmhrl.skills.option_env import OptionEnv

if TYPE_CHECKING:  # torch and the learners (TensorDict, TorchRL) load when a part is built that
    import torch  # needs them, so check() (a config's errors) runs before any of it

    from llmhrl.learners.ppo import PPOLearner


class ConfigError(UserError, ValueError):
    """A config that cannot run; the message names the problem and the fix."""


def skill_library(cfg: DictConfig):
    kind = cfg.get("skills", {}).get("name", "planner")
    if kind == "learned":
        if cfg.env.name not in ("minigrid", "crafter"):
            raise ConfigError(f"skills=learned exists for env=minigrid and env=crafter; env={cfg.env.name} "
                              f"runs with skills=planner")
        from llmhrl.skills.learned import learned_minigrid_skills
        from llmhrl.skills.learned_crafter import learned_crafter_skills

        kw = {"fight": bool(cfg.skills.get("fight", True))} if cfg.env.name == "crafter" else {}
        make = learned_minigrid_skills if cfg.env.name == "minigrid" else learned_crafter_skills
        try:
            return make(cfg.skills.weights, budget=cfg.env.skill_budget, sample=cfg.skills.sample,
                        seed=int(cfg.seed), escape=cfg.skills.get("escape", 1), **kw)
        except FileNotFoundError as e:
            raise ConfigError(str(e)) from None
    if kind != "planner":
        raise ConfigError(f"unknown skills={kind}; choose skills=planner or skills=learned")
    if cfg.env.name == "minigrid":
        from llmhrl.skills.minigrid import minigrid_skills

        return minigrid_skills(budget=cfg.env.skill_budget)
    if cfg.env.name == "crafter":
        from llmhrl.skills.crafter import crafter_skills

        return crafter_skills(budget=cfg.env.skill_budget)
    if cfg.env.name == "skillhack":
        from llmhrl.skills.skillhack import skillhack_skills

        return skillhack_skills(budget=cfg.env.skill_budget)
    if cfg.env.name == "uarm":
        from llmhrl.skills.uarm import uarm_skills

        return uarm_skills(budget=cfg.env.skill_budget)
    raise ConfigError(f"env={cfg.env.name} has no skill library; available: env=minigrid, env=crafter, "
                      f"env=skillhack, env=uarm")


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

    base = OmegaConf.load(Path(__file__).resolve().parents[2] / "conf" / "config.yaml")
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
    otherwise pair Crafter's task with the default env's skills)."""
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
        answer_map(cfg)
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


def option_env(cfg: DictConfig, shaped: bool = True) -> OptionEnv:
    """The option env of the config's task; with the shaped baseline's sub-task rewards during
    training (``shaped=False`` for evaluation, which scores the task's own reward)."""
    check_task(cfg)  # every command that builds one (train, prior inspect, skill probes)
    max_decisions = cfg.task.get("max_decisions") or cfg.env.max_decisions  # a task may need more
    game = cfg.env.get("game")  # the env family's game knobs (Crafter's easier variant)
    env = make_task(cfg.task.name, **(OmegaConf.to_container(game, resolve=True) if game is not None else {}))
    bonus = float(cfg.method.get("shaping_reward", 0.0) or 0.0)
    if shaped and bonus:
        from llmhrl.envs.shaping import SubtaskShaping

        env = SubtaskShaping(env, bonus)
    return OptionEnv(env, skill_library(cfg), gamma=cfg.learner.gamma, max_decisions=max_decisions,
                     time_obs=bool(cfg.env.get("time_obs", False)))


def eval_envs(cfg: DictConfig, episodes: int | None = None) -> list[OptionEnv]:
    """The evaluation's option envs (the task's own reward): ``eval.batch`` of its ``episodes``
    (default ``eval.episodes``) run side by side, one batched forward per step."""
    n = int(cfg.eval.episodes if episodes is None else episodes)
    width = max(1, min(n, int(cfg.eval.get("batch", 16) or 1)))
    return [option_env(cfg, shaped=False) for _ in range(width)]


LLM_PRIORS = ("openai", "litellm", "local", "replay")
PRIORS = ("smollm", "minilm", "simulated", "hf", *LLM_PRIORS)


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


def prior_provider(cfg: DictConfig, preflight: bool | None = None) -> PriorProvider:
    """The configured prior, its answers mapped by ``prior.answers``."""
    provider = _provider(cfg, preflight)
    provider.set_answers(answer_map(cfg))
    return provider


def _provider(cfg: DictConfig, preflight: bool | None = None) -> PriorProvider:
    name = cfg.prior.name
    if name == "minilm":
        from llmhrl.priors.minilm import MiniLMPrior

        return MiniLMPrior(done_rank=cfg.prior.done_rank,
                           constraint_threshold=cfg.prior.constraint_threshold,
                           yes_margin=cfg.prior.yes_margin)
    if name == "simulated":
        from llmhrl.priors.simulated import SimulatedPrior

        return SimulatedPrior(error_rate=cfg.prior.error_rate, seed=cfg.prior.seed)
    if name == "smollm":
        return smollm_prior(cfg)
    if name == "hf":
        from llmhrl.priors.hf import HFPrior

        return HFPrior(cfg.prior.path, _prompts(cfg), soft=cfg.prior.soft,
                       batch_size=cfg.prior.batch_size, max_length=cfg.prior.max_length)
    if name in LLM_PRIORS:
        return llm_prior(cfg, cfg.prior.preflight if preflight is None else preflight)
    raise ConfigError(f"unknown prior {name!r}; choose one of {', '.join(PRIORS)}")


def _skill_text_style(cfg: DictConfig) -> str:
    """prior.skill_text, else the env's prompt.skill_text, else the paper's strings."""
    return cfg.prior.get("skill_text") or OmegaConf.select(cfg, "env.prompt.skill_text", default="paper")


def smollm_prior(cfg: DictConfig) -> PriorProvider:
    """A local generative LLM (the shipped SmolLM2-135M-Instruct, or prior.path), its answers
    through the shared disk cache."""
    from llmhrl.priors.cache import CacheError, ResponseCache, default_dir
    from llmhrl.priors.prompts import skill_text
    from llmhrl.priors.smollm import SHIPPED_ANSWERS, SmolLMPrior

    p = cfg.prior
    style = _skill_text_style(cfg)
    threads = p.get("threads") or OmegaConf.select(cfg, "train.torch_threads")
    try:
        fn = skill_text(style)
        cache = ResponseCache(default_dir(p.cache_dir), p.cache_size_gb) if p.cache else None
        return SmolLMPrior(_prompts(cfg).with_skill_text(fn), path=p.path, soft=p.soft, dtype=p.dtype,
                           device=p.device, threads=threads if isinstance(threads, int) else None,
                           batch_size=p.batch_size, calibrate=p.calibrate, skill_text=fn, cache=cache,
                           shipped=_shipped_file(p.get("shipped", True), SHIPPED_ANSWERS))
    except (CacheError, FileNotFoundError, ValueError) as e:
        raise ConfigError(str(e)) from None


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


def _prompts(cfg: DictConfig):
    from llmhrl.priors.prompts import PromptSet

    if "prompt" not in cfg.env:
        raise ConfigError(f"env={cfg.env.name} has no prompt: add a prompt: section to conf/env/{cfg.env.name}.yaml")
    return PromptSet.from_config(cfg.env.prompt)


def _litellm_model(cfg: DictConfig) -> str:
    model = str(cfg.prior.model)
    if cfg.prior.name in ("openai", "local") and "/" not in model:
        return f"openai/{model}"  # OpenAI protocol; for local servers with prior.api_base
    return model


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


def llm_prior(cfg: DictConfig, preflight: bool = True):
    from llmhrl.priors.cache import CacheError, ResponseCache, default_dir, read_records
    from llmhrl.priors.llm import LiteLLMClient, LLMPrior, RecordStore, ReplayClient

    p = cfg.prior
    common = dict(mode=p.mode, soft=p.soft, unparsed_value=p.unparsed_value, on_failure=p.on_failure,
                  max_tokens=p.max_tokens, batched_max_tokens=p.batched_max_tokens,
                  temperature=p.temperature, concurrency=p.concurrency)
    try:
        if p.name == "replay":
            if p.file:
                records, source = list(read_records(p.file)), str(p.file)  # a file, or a directory of them
            else:
                directory = default_dir(p.cache_dir)
                records, source = list(ResponseCache(directory, p.cache_size_gb).records()), str(directory)
            if p.model:
                records = [r for r in records if r["identity"].get("model") == p.model]
            ids = sorted({(r["identity"]["provider"], r["identity"]["model"]) for r in records})
            if not ids:
                raise ConfigError(f"prior=replay: {source} holds no recorded answers"
                                  + (f" for model {p.model}" if p.model else ""))
            if len(ids) > 1:
                raise ConfigError(f"prior=replay: {source} mixes {ids}; pick one with prior.model=NAME")
            provider, model = ids[0]
            return LLMPrior(f"replay({provider}:{model})", {"provider": provider, "model": model},
                            ReplayClient(source), _prompts(cfg), cache=RecordStore(records), **common)
        if preflight:
            check_prior_access(cfg)
        client = LiteLLMClient(_litellm_model(cfg), api_base=p.api_base, api_key_env=p.api_key_env,
                               dummy_key="no-key" if p.name == "local" else None, timeout=p.timeout,
                               retries=p.retries, backoff=p.backoff, max_backoff=p.max_backoff,
                               verbose=bool(p.get("verbose", False)))
        cache = ResponseCache(default_dir(p.cache_dir), p.cache_size_gb) if p.cache else None
    except (CacheError, FileNotFoundError) as e:
        raise ConfigError(str(e)) from None
    return LLMPrior(f"{p.name}({p.model})", {"provider": p.name, "model": str(p.model)}, client,
                    _prompts(cfg), cache=cache, **common)


def prior_query(provider: PriorProvider, env: OptionEnv, skills: tuple[str, ...]) -> PriorQuery:
    """The paper's question for every skill at ``env``'s current (goal, l_traj); the task's
    oracle sub-task is attached only for providers that read it (the simulated prior)."""
    oracle = env.unwrapped.oracle_subtask() if provider.needs_oracle else None
    return PriorQuery(env.goal, env.l_traj, skills, oracle, env.state_text, env.done_skills)


def prior_fn(provider: PriorProvider, skills: list[str]):
    """envs -> p_CS for each env's current (goal, l_traj)."""
    skills_t = tuple(skills)

    def fn(envs) -> torch.Tensor:
        return p_cs(provider.answer_many([prior_query(provider, e, skills_t) for e in envs]))

    return fn


LEARNERS = ("ppo", "impala", "qlearning")


def learner(cfg: DictConfig, env: OptionEnv) -> PPOLearner:
    """The high-level learner: PPO, or the IMPALA-style learner (its actors are built by
    :func:`collector`)."""
    if cfg.learner.name == "ppo":
        from llmhrl.learners.ppo import PPOConfig, PPOLearner

        conf_cls, cls = PPOConfig, PPOLearner
    elif cfg.learner.name == "impala":
        from llmhrl.learners.impala import ImpalaConfig, ImpalaLearner

        conf_cls, cls = ImpalaConfig, ImpalaLearner
    else:
        raise ConfigError(f"unknown learner {cfg.learner.name!r}; available: "
                          + ", ".join(f"learner={n}" for n in LEARNERS))
    names = {f.name for f in fields(conf_cls)}
    lcfg = conf_cls(**{k: v for k, v in cfg.learner.items() if k in names})
    device = resolve_device(OmegaConf.select(cfg, "train.device", default="auto"), "train.device")
    return cls(env.observation_spec(), env.n_actions, lcfg, env.skill_tokens(), env.vocab_size,
               device=device)


def collector(cfg: DictConfig, learner_, envs: list[OptionEnv] | None = None):
    """Where rollouts come from: option envs stepped in this process (PPO) or the IMPALA
    learner's actor processes, each building its own envs, network and prior from ``cfg``."""
    from llmhrl.learners.rollout import Collector

    if cfg.learner.name == "impala":
        from llmhrl.learners.impala import ActorPool

        container = OmegaConf.to_container(cfg, resolve=True)
        return ActorPool(learner_, actor_parts, (container,), int(cfg.learner.num_actors), int(cfg.seed))
    return Collector(envs, learner_, envs[0].n_actions, seed=cfg.seed)


def actor_parts(container: dict):
    """An IMPALA actor's own parts (runs in the actor process): its option envs, a network of
    the learner's shape, and the prior function with its provider (None for methods without)."""
    cfg = OmegaConf.create(container)
    cfg.train.device = "cpu"  # actors step envs on the CPU; train.device is the learner's
    envs = [option_env(cfg) for _ in range(int(cfg.learner.num_envs))]
    learner_ = learner(cfg, envs[0])
    provider = prior_provider(cfg, preflight=False) if cfg.method.use_prior else None  # the learner checked it
    fn = prior_fn(provider, envs[0].library.descriptions) if provider is not None else None
    return envs, learner_, fn, provider


def threads(setting, learner_cfg=None) -> int:
    """``train.torch_threads``: a number, or ``auto`` = this process's share of the cores.

    ``auto`` gives a lone run every core it may use (its CPU affinity, which Slurm sets to the
    job's allocation) and a job of a local joblib sweep ``cores // n_jobs``; under another
    launcher, ``SLURM_CPUS_PER_TASK`` or ``OMP_NUM_THREADS`` (Ray sets it to the task's CPUs),
    else one. The
    resolved number is written to the run's config.yaml: results are reproducible for a given
    thread count, and the float reductions of several threads differ in the last bits from one.
    """
    if str(setting) != "auto":
        n = int(setting)
        if n < 1:
            raise ConfigError(f"train.torch_threads must be >= 1 or auto, got {setting}")
        return n
    n = _auto_threads()
    if learner_cfg is not None and learner_cfg.get("name") == "impala":
        # the IMPALA learner leaves a core to each actor process (one thread each): idle torch
        # threads spin and would take the actors' time
        n = max(1, n - int(learner_cfg.num_actors))
    return n


def _cores() -> int:
    """The cores this process may use (its CPU affinity, which Slurm sets to the job's allocation)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def busy_cores(interval: float = 0.2) -> float | None:
    """How many cores other processes keep busy now: the machine's CPU time over ``interval``
    seconds (``/proc/stat``), less this process's own; the one-minute load average where there is
    no ``/proc/stat`` (it lags: just after other work ended it still reads it); None if neither."""
    def times():
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:9]]
        return sum(v), v[3] + v[4]  # all, idle + iowait

    try:
        (t0, i0), own0 = times(), time.process_time()
        time.sleep(interval)
        (t1, i1), own1 = times(), time.process_time()
    except (OSError, ValueError, IndexError):
        try:
            return os.getloadavg()[0]
        except (OSError, AttributeError):
            return None
    if t1 <= t0:
        return 0.0
    busy = (t1 - t0 - (i1 - i0)) / (t1 - t0) * (os.cpu_count() or 1)
    return max(0.0, busy - (own1 - own0) / interval)


def crowded(threads: int, cores: int | None = None, busy: float | None = None,
            machine: int | None = None) -> str | None:
    """A warning when this run's torch threads would share their cores with other work, else None.

    Idle torch (OpenMP) threads spin while they wait for each other; on a machine whose cores
    other processes already use, a run of several threads then runs several times slower than
    one of one thread (measured: UnlockReach, 30k steps, 2 cores, two other jobs running: 98 s
    with 2 threads, 26 s with 1; idle: 15 s and 18 s). ``busy``: the cores others use
    (:func:`busy_cores`), counted over the whole machine, so where this process may use only some
    of its cores (``cores`` < ``machine``: Slurm, a container's CPU set) nothing is said."""
    if threads <= 1:
        return None
    cores = cores or _cores()
    if (machine or os.cpu_count() or cores) > cores:
        return None
    busy = busy_cores() if busy is None else busy
    if busy is None or busy + threads <= cores + 0.8:  # less than about a core of others' work
        return None
    return (f"{threads} torch threads on {cores} cores of which other processes keep {busy:.1f} busy: "
            f"waiting threads spin and can slow this run several times over; "
            f"train.torch_threads={max(1, int(cores - busy + 0.5))} avoids that (another thread "
            f"count sums floats in another order, so metrics differ in the last bits)")


def _auto_threads() -> int:
    cores = _cores()
    try:
        from hydra.core.hydra_config import HydraConfig
        from hydra.types import RunMode

        hc = HydraConfig.get()
        if hc.mode == RunMode.MULTIRUN:
            jobs = hc.launcher.get("n_jobs")
            if jobs is not None:  # joblib: n_jobs <= 0 means one job per core
                jobs = int(jobs) if int(jobs) > 0 else cores
                return max(1, cores // jobs)
            env = os.environ.get("SLURM_CPUS_PER_TASK") or os.environ.get("OMP_NUM_THREADS") or 1
            return max(1, int(env))
    except ValueError:  # not under Hydra
        pass
    return max(1, min(cores, 8))


def set_threads(n: int) -> None:
    import torch

    torch.set_num_threads(int(n))
    os.environ.setdefault("OMP_NUM_THREADS", str(n))
    keep_freed_memory()


def keep_freed_memory(limit: int = 1 << 30) -> bool:
    """Let glibc's malloc reuse freed blocks of up to ``limit`` bytes instead of returning them to
    the system (``mallopt`` M_MMAP_THRESHOLD and M_TRIM_THRESHOLD).

    Every minibatch allocates and frees the same few-MB tensors; by default each is a fresh
    ``mmap`` whose pages fault in again. On a 100k-step KeyCorridor v1 run (2-core CPU, under
    cProfile, so a relative number) the PPO update took 29.5 s with it against 36.6 s without.
    The process keeps its peak heap instead of shrinking after it. A no-op where the C library
    is not glibc; returns whether it applied."""
    import ctypes
    import ctypes.util

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    m_trim_threshold, m_mmap_threshold = -1, -3
    return bool(mallopt(m_mmap_threshold, limit)) and bool(mallopt(m_trim_threshold, limit))
