"""llmhrl's own parts, registered by name (:mod:`llmhrl.registry`): the skill library of each env,
the priors and the learners. A user's module registers its own the same way; nothing here is
edited to add one."""

from __future__ import annotations

from dataclasses import fields

from omegaconf import DictConfig, OmegaConf

from llmhrl import registry
from llmhrl.priors.base import PriorProvider
from llmhrl.runner.checks import ConfigError, _shipped_file, _skill_text_style, check_learner, check_prior_access


# --- skill libraries: registry.skills(env, library) ------------------------------------------

def _planner(module: str, fn: str):
    def make(cfg: DictConfig):
        import importlib

        return getattr(importlib.import_module(module), fn)(budget=cfg.env.skill_budget)

    return make


registry.skills("minigrid", maker=_planner("llmhrl.skills.minigrid", "minigrid_skills"))
registry.skills("crafter", maker=_planner("llmhrl.skills.crafter", "crafter_skills"))
registry.skills("skillhack", maker=_planner("llmhrl.skills.skillhack", "skillhack_skills"))
registry.skills("uarm", maker=_planner("llmhrl.skills.uarm", "uarm_skills"))


def _learned(cfg: DictConfig, make, **kw):
    try:
        return make(cfg.skills.weights, budget=cfg.env.skill_budget, sample=cfg.skills.sample,
                    seed=int(cfg.seed), escape=cfg.skills.get("escape", 1), **kw)
    except FileNotFoundError as e:
        raise ConfigError(str(e)) from None


@registry.skills("minigrid", "learned")
def learned_minigrid(cfg: DictConfig):
    from llmhrl.skills.learned import learned_minigrid_skills

    return _learned(cfg, learned_minigrid_skills)


@registry.skills("crafter", "learned")
def learned_crafter(cfg: DictConfig):
    from llmhrl.skills.learned_crafter import learned_crafter_skills

    return _learned(cfg, learned_crafter_skills, fight=bool(cfg.skills.get("fight", True)))


# --- priors: registry.prior(name) --------------------------------------------------------------

@registry.prior("minilm")
def minilm_prior(cfg: DictConfig) -> PriorProvider:
    from llmhrl.priors.minilm import MiniLMPrior

    return MiniLMPrior(done_rank=cfg.prior.done_rank, constraint_threshold=cfg.prior.constraint_threshold,
                       yes_margin=cfg.prior.yes_margin)


@registry.prior("simulated")
def simulated_prior(cfg: DictConfig) -> PriorProvider:
    from llmhrl.priors.simulated import SimulatedPrior

    return SimulatedPrior(error_rate=cfg.prior.error_rate, seed=cfg.prior.seed)


@registry.prior("hf")
def hf_prior(cfg: DictConfig) -> PriorProvider:
    from llmhrl.priors.hf import HFPrior

    return HFPrior(cfg.prior.path, _prompts(cfg), soft=cfg.prior.soft,
                   batch_size=cfg.prior.batch_size, max_length=cfg.prior.max_length)


@registry.prior("smollm")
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



def _prompts(cfg: DictConfig):
    from llmhrl.priors.prompts import PromptSet

    if cfg.env.get("prompt") is None:  # the env schema holds the key, empty where an env has none
        raise ConfigError(f"env={cfg.env.name} has no prompt: add a prompt: section to conf/env/{cfg.env.name}.yaml")
    return PromptSet.from_config(cfg.env.prompt)


def _litellm_model(cfg: DictConfig) -> str:
    model = str(cfg.prior.model)
    if cfg.prior.name in ("openai", "local") and "/" not in model:
        return f"openai/{model}"  # OpenAI protocol; for local servers with prior.api_base
    return model



def llm_prior(cfg: DictConfig, preflight: bool | None = None):
    from llmhrl.priors.cache import CacheError, ResponseCache, default_dir, read_records
    from llmhrl.priors.llm import LiteLLMClient, LLMPrior, RecordStore, ReplayClient

    p = cfg.prior
    preflight = p.preflight if preflight is None else preflight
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



for _name in ("openai", "litellm", "local", "replay"):  # one provider over litellm, or a record of one
    registry.prior(_name, llm_prior)


# --- learners: registry.learner(name) ----------------------------------------------------------

def _torch_learner(conf_path: str, cls_path: str):
    """The maker of a learner whose settings are a dataclass: ``cfg.learner`` is checked against
    its schema first (a misspelt key was once dropped, and the run trained the default)."""
    def make(cfg: DictConfig, env, device):
        import importlib

        check_learner(cfg)
        mod = importlib.import_module(conf_path)
        conf_name, cls_name = cls_path.split(":")
        conf_cls, cls = getattr(mod, conf_name), getattr(mod, cls_name)
        names = {f.name for f in fields(conf_cls)}
        lcfg = conf_cls(**{k: v for k, v in cfg.learner.items() if k in names})
        return cls(env.observation_spec(), env.n_actions, lcfg, env.skill_tokens(), env.vocab_size,
                   device=device)

    return make


registry.learner("ppo", _torch_learner("llmhrl.learners.ppo", "PPOConfig:PPOLearner"))
registry.learner("impala", _torch_learner("llmhrl.learners.impala", "ImpalaConfig:ImpalaLearner"))
