"""Config -> built parts. Every check that can fail on bad input runs here, before training."""

from __future__ import annotations

import os
from dataclasses import fields

import torch
from omegaconf import DictConfig

from llmhrl.envs import TASKS, make_task
from llmhrl.learners.ppo import PPOConfig, PPOLearner
from llmhrl.priors.base import PriorProvider, PriorQuery, p_cs
from llmhrl.skills.option_env import OptionEnv


class ConfigError(ValueError):
    """A config that cannot run; the message names the problem and the fix."""


def skill_library(cfg: DictConfig):
    if cfg.env.name == "minigrid":
        from llmhrl.skills.minigrid import minigrid_skills

        return minigrid_skills(budget=cfg.env.skill_budget)
    raise ConfigError(f"env={cfg.env.name} has no skill library yet; available: env=minigrid")


def check(cfg: DictConfig) -> None:
    if cfg.task.name not in TASKS:
        raise ConfigError(f"unknown task {cfg.task.name!r}; choose one of {sorted(TASKS)}")
    if cfg.task.env != cfg.env.name:
        raise ConfigError(
            f"task={cfg.task.name} belongs to env={cfg.task.env}, not env={cfg.env.name}; "
            f"run with env={cfg.task.env}"
        )
    if int(cfg.train.env_steps) <= 0:
        raise ConfigError(f"train.env_steps must be positive, got {cfg.train.env_steps}")
    if cfg.method.use_prior and cfg.prior.name == "none":
        raise ConfigError(f"method={cfg.method.name} needs a prior; pass e.g. prior=minilm or prior=simulated")


def option_env(cfg: DictConfig) -> OptionEnv:
    max_decisions = cfg.task.get("max_decisions") or cfg.env.max_decisions  # a task may need more
    return OptionEnv(make_task(cfg.task.name), skill_library(cfg), gamma=cfg.learner.gamma,
                     max_decisions=max_decisions)


def prior_provider(cfg: DictConfig) -> PriorProvider:
    name = cfg.prior.name
    if name == "minilm":
        from llmhrl.priors.minilm import MiniLMPrior

        return MiniLMPrior(done_rank=cfg.prior.done_rank,
                           constraint_threshold=cfg.prior.constraint_threshold,
                           yes_margin=cfg.prior.yes_margin)
    if name == "simulated":
        from llmhrl.priors.simulated import SimulatedPrior

        return SimulatedPrior(error_rate=cfg.prior.error_rate, seed=cfg.prior.seed)
    raise ConfigError(f"unknown prior {name!r}; choose prior=minilm or prior=simulated")


def prior_fn(provider: PriorProvider, skills: list[str]):
    """envs -> p_CS for each env's current (goal, l_traj): the paper's question for every skill."""
    skills_t = tuple(skills)

    def fn(envs) -> torch.Tensor:
        queries = [
            PriorQuery(e.goal, e.l_traj, skills_t,
                       e.unwrapped.oracle_subtask() if provider.needs_oracle else None)
            for e in envs
        ]
        return p_cs(provider.answer_many(queries))

    return fn


def learner(cfg: DictConfig, env: OptionEnv) -> PPOLearner:
    if cfg.learner.name != "ppo":
        raise ConfigError(f"unknown learner {cfg.learner.name!r}; available: learner=ppo")
    names = {f.name for f in fields(PPOConfig)}
    pcfg = PPOConfig(**{k: v for k, v in cfg.learner.items() if k in names})
    return PPOLearner(env.observation_spec(), env.n_actions, pcfg, env.skill_tokens(), env.vocab_size)


def set_threads(n: int) -> None:
    torch.set_num_threads(int(n))
    os.environ.setdefault("OMP_NUM_THREADS", str(n))
