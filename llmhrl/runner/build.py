"""Config -> built parts: the run's option envs, prior and learner, each made by the maker that
:mod:`llmhrl.registry` holds for its name (llmhrl's own in :mod:`llmhrl.runner.parts`, a user's
from its plugin). The config is checked first (:mod:`llmhrl.runner.checks`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from omegaconf import DictConfig, OmegaConf

from llmhrl import registry
from llmhrl.devices import resolve_device
from llmhrl.envs import make_task
from llmhrl.priors.base import PriorProvider, PriorQuery, p_cs
from llmhrl.runner.checks import ConfigError, answer_map, check, check_task  # noqa: F401  (re-exported)
from llmhrl.skills.option_env import OptionEnv

if TYPE_CHECKING:  # torch and the learners (TensorDict, TorchRL) load when a part is built that
    import torch  # needs them, so check() (a config's errors) runs before any of it

    from llmhrl.learners.ppo import PPOLearner


def skill_library(cfg: DictConfig):
    """The skill library ``skills=<name>`` of the config's env."""
    registry.load_plugins(cfg)
    kind = OmegaConf.select(cfg, "skills.name", default="planner")
    have = [n.split("/")[1] for n in registry.names("skills") if n.startswith(f"{cfg.env.name}/")]
    if not have:
        raise ConfigError(f"env={cfg.env.name} has no skill library: register one with "
                          f"llmhrl.registry.skills({cfg.env.name!r}) in the env's plugin")
    make = registry.get("skills", f"{cfg.env.name}/{kind}", "skill library",
                        f" (env={cfg.env.name} has skills={', skills='.join(have)})")
    return make(cfg)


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


def prior_provider(cfg: DictConfig, preflight: bool | None = None) -> PriorProvider:
    """The configured prior (``preflight``: whether a language-model prior checks that it can be
    reached, default ``prior.preflight``), its answers mapped by ``prior.answers``."""
    registry.load_plugins(cfg)
    make = registry.get("prior", cfg.prior.name, "prior")
    provider = make(cfg, preflight) if cfg.prior.name in _PREFLIGHT else make(cfg)
    provider.set_answers(answer_map(cfg))
    return provider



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


_PREFLIGHT = ("openai", "litellm", "local", "replay")  # the makers that take ``preflight``


def learner(cfg: DictConfig, env: OptionEnv) -> PPOLearner:
    """The high-level learner ``learner=<name>`` (the IMPALA learner's actors are built by
    :func:`collector`)."""
    registry.load_plugins(cfg)
    make = registry.get("learner", cfg.learner.name, "learner",
                        "; learner=qlearning is the uArm tasks' tabular learner")
    device = resolve_device(OmegaConf.select(cfg, "train.device", default="auto"), "train.device")
    return make(cfg, env, device)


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

