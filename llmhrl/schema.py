"""Typed configs: a dataclass schema per config section, registered with Hydra's ConfigStore and
named first in each group option's defaults list (``- /schema/learner/ppo@_here_``).

Hydra then rejects a value of the wrong type (``learner.lr=abc``, ``seed=1.5``,
``train.progress=maybe``) in its own words, naming the key, when it composes the config. What a
type cannot say, :func:`validate` checks before anything is built, from each field's
``metadata["check"]`` (:func:`llmhrl.learners.settings.setting`): a range (``count``,
``index``, ``positive``, ``nonneg``, ``unit``, ``closed_unit``), a flag, or a set of values; and
a key that the schema lacks (``+eval.evry=5``, which Hydra's message for a mistyped key suggests),
named with the settings it may mean. A user's own option (a prior or learner of a plugin) has no
schema here and is not checked by it.

The checks that span sections (a method that needs a prior, a task of another env, a budget that
the learner needs) stay in :mod:`llmhrl.runner.checks`.
"""

from __future__ import annotations

import dataclasses
import difflib
import typing
from dataclasses import dataclass, field
from typing import Any, Optional

from omegaconf import MISSING, DictConfig, OmegaConf

from llmhrl.envs import TASKS as _builtin_tasks
from llmhrl.envs import task_env
from llmhrl.errors import UserError
from llmhrl.learners.schedules import LAMBDA_KINDS
from llmhrl.learners.settings import ImpalaConfig, PPOConfig, QConfig, setting
from llmhrl.runner.loggers import WANDB_MODES


class ConfigError(UserError, ValueError):
    """A config that cannot run; the message names the problem and the fix."""




# --- the run: conf/config.yaml ---------------------------------------------------------------

@dataclass
class TrainSchema:
    env_steps: Optional[int] = setting(None, "count", hint=" (a budget in primitive environment steps)")
    episodes: Optional[int] = setting(None, "count", hint=" (learner=qlearning's budget)")
    device: str = "auto"
    torch_threads: Any = "auto"
    checkpoint_every: int = setting(5, "count", hint=" (iterations between checkpoints)")
    checkpoint_interval_s: float = setting(
        30.0, "nonneg", hint=" (seconds between checkpoints; 0: every checkpoint_every)")
    progress: bool = setting(True, "flag")
    force: bool = setting(False, "flag")


@dataclass
class EvalSchema:
    episodes: int = setting(100, "count", hint=" (the final evaluation's layouts: its eval.json is what "
                                                "marks a run finished)")
    greedy: bool = setting(False, "flag")
    batch: int = setting(16, "count", hint=" (episodes evaluated side by side)")
    every: int = setting(0, "index", hint=" (primitive steps between evaluations during training; 0: none)")
    every_episodes: int = setting(20, "count")


@dataclass
class RunSchema:
    seed: int = setting(0, "index")
    train: TrainSchema = field(default_factory=TrainSchema)
    eval: EvalSchema = field(default_factory=EvalSchema)
    # the groups: each option brings its own schema (below) or, a user's option, none
    env: Any = None
    task: Any = None
    method: Any = None
    prior: Any = None
    learner: Any = None
    skills: Any = None
    logger: Any = None


# --- method ------------------------------------------------------------------------------------

@dataclass
class LambdaSchedule:
    kind: str = setting("linear", LAMBDA_KINDS)
    start: float = 1.0
    end: float = 0.0
    end_frac: float = setting(0.8, "closed_unit", hint=" (the fraction of the budget at which lambda "
                                                       "reaches its end)")


@dataclass
class MethodSchema:
    name: str = MISSING
    use_prior: bool = setting(False, "flag")
    learns: bool = setting(True, "flag")
    policy: str = setting("learned", ("learned", "oracle", "saycan"))
    shaping_reward: float = 0.0
    lambda_schedule: LambdaSchedule = field(default_factory=LambdaSchedule)


# --- learner: the learners' own settings, with their name ----------------------------------------

@dataclass
class PPOSchema(PPOConfig):
    name: str = "ppo"


@dataclass
class ImpalaSchema(ImpalaConfig):
    name: str = "impala"


@dataclass
class QLearningSchema(QConfig):
    name: str = "qlearning"


# --- logger --------------------------------------------------------------------------------------

@dataclass
class JsonlLoggerSchema:
    name: str = "jsonl"


@dataclass
class WandbLoggerSchema:
    name: str = "wandb"
    project: str = "llmhrl"
    mode: str = setting("auto", WANDB_MODES)


# --- prior: the ones without a language model's settings -----------------------------------------

@dataclass
class NoPriorSchema:
    name: str = "none"


@dataclass
class MinilmPriorSchema:
    name: str = "minilm"
    done_rank: int = setting(2, "count")
    constraint_threshold: float = 0.75
    yes_margin: float = setting(0.05, "nonneg")
    answers: str = "soft"


@dataclass
class SimulatedPriorSchema:
    name: str = "simulated"
    error_rate: float = setting(0.1, "closed_unit", hint=" (the chance that an answer is flipped)")
    seed: int = 0
    answers: str = "soft"


# --- env, task, skills: llmhrl's own options (a user's have no schema) --------------------------

@dataclass
class EnvSchema:
    name: str = MISSING
    skill_budget: int = setting(64, "count", hint=" (primitive steps a skill may take)")
    max_decisions: int = setting(24, "count", hint=" (high-level decisions per episode)")
    time_obs: bool = setting(False, "flag")
    game: Any = None       # the task classes' keyword arguments (they differ by env)
    robot: Any = None      # uArm: the arm's serial port and poses
    prompt: Any = None     # the question an LLM prior is asked (llmhrl/priors/prompts.py)


@dataclass
class TaskSchema:
    name: str = MISSING
    env: str = MISSING
    env_steps: Optional[int] = setting(None, "count", hint=" (the task's budget in primitive steps)")
    episodes: Optional[int] = setting(None, "count", hint=" (learner=qlearning's budget)")
    max_decisions: Optional[int] = setting(None, "count", hint=" (high-level decisions per episode)")


@dataclass
class PlannerSkillsSchema:
    name: str = "planner"


@dataclass
class LearnedSkillsSchema:
    name: str = "learned"
    weights: Optional[str] = None
    sample: bool = setting(True, "flag")
    escape: Optional[int] = setting(1, "count", hint=" (returns to a pose before the skill samples hotter; "
                                                     "null: off)")
    fight: bool = setting(True, "flag")
    pretrain: Any = None   # llmhrl skills pretrain (checked by llmhrl/runner/pretrain.py)


# --- the language-model priors ---------------------------------------------------------------------

@dataclass
class LLMPriorSchema:
    """conf/prior/_llm.yaml: the providers over HTTP (openai, litellm, local) and their replay."""

    name: str = MISSING
    model: Optional[str] = MISSING   # openai names one; local and litellm ask for it (???)
    api_base: Optional[str] = None
    api_key_env: Optional[str] = None
    file: Optional[str] = None   # replay: the recorded answers
    mode: str = setting("per_skill", ("per_skill", "batched"),
                        hint="per_skill: one question per skill, the paper's; batched: one request per decision")
    soft: bool = setting(False, "flag")
    temperature: float = setting(0.0, "nonneg")
    max_tokens: int = setting(3, "count")
    batched_max_tokens: int = setting(512, "count")
    timeout: float = setting(30.0, "positive", hint=" (seconds per request)")
    retries: int = setting(4, "index")
    backoff: float = setting(1.0, "nonneg")
    max_backoff: float = setting(30.0, "nonneg")
    on_failure: str = setting("stop", ("stop", "skip"))
    unparsed_value: float = 0.0
    concurrency: int = setting(4, "count")
    cache: bool = setting(True, "flag")
    cache_dir: Optional[str] = None
    cache_size_gb: float = setting(2.0, "positive")
    preflight: bool = setting(True, "flag")
    verbose: bool = setting(False, "flag")
    answers: str = "soft"


@dataclass
class SmolLMPriorSchema:
    name: str = "smollm"
    path: Optional[str] = None
    device: str = "auto"
    dtype: str = "float32"
    threads: Optional[int] = setting(None, "count")
    batch_size: int = setting(64, "count")
    soft: bool = setting(True, "flag")
    calibrate: bool = setting(False, "flag")
    skill_text: Optional[str] = None
    cache: bool = setting(True, "flag")
    cache_dir: Optional[str] = None
    cache_size_gb: float = setting(2.0, "positive")
    shipped: Any = True    # true, false, or a file of `llmhrl prior export`
    answers: str = "soft"


@dataclass
class HFPriorSchema:
    name: str = "hf"
    path: str = MISSING
    soft: bool = setting(False, "flag")
    batch_size: int = setting(16, "count")
    max_length: int = setting(2048, "count")
    answers: str = "soft"


# llmhrl's own tasks and env families (a task added to llmhrl/envs gets its schema by being there)
TASK_NAMES = tuple(_builtin_tasks)
ENVS = tuple(sorted({task_env(t) for t in TASK_NAMES}))


# (section, option) -> schema; option None: every option of the section
SCHEMAS: dict[tuple[str, str | None], type] = {
    ("method", None): MethodSchema,
    ("learner", "ppo"): PPOSchema,
    ("learner", "impala"): ImpalaSchema,
    ("learner", "qlearning"): QLearningSchema,
    ("logger", "jsonl"): JsonlLoggerSchema,
    ("logger", "wandb"): WandbLoggerSchema,
    ("prior", "none"): NoPriorSchema,
    ("prior", "minilm"): MinilmPriorSchema,
    ("prior", "simulated"): SimulatedPriorSchema,
    **{("prior", p): LLMPriorSchema for p in ("openai", "litellm", "local", "replay")},
    ("prior", "smollm"): SmolLMPriorSchema,
    ("prior", "hf"): HFPriorSchema,
    **{("env", e): EnvSchema for e in ENVS},
    **{("task", t): TaskSchema for t in TASK_NAMES},
    ("skills", "planner"): PlannerSkillsSchema,
    ("skills", "learned"): LearnedSkillsSchema,
}


def register() -> None:
    """Store the schemas in Hydra's ConfigStore: ``schema/run`` (conf/config.yaml's first default),
    ``schema/method``, ``schema/<section>/<option>``. Idempotent."""
    from hydra.core.config_store import ConfigStore

    cs = ConfigStore.instance()
    cs.store(group="schema", name="run", node=RunSchema)
    for (section, option), schema in SCHEMAS.items():
        if option is None:
            cs.store(group="schema", name=section, node=schema)
        else:
            cs.store(group=f"schema/{section}", name=option, node=schema)


# --- the checks that a type cannot make -----------------------------------------------------------

_WANT = {"count": "a whole number >= 1", "index": "a whole number >= 0", "positive": "a number > 0",
         "nonneg": "a number >= 0", "unit": "a number in (0, 1]", "closed_unit": "a number in [0, 1]",
         "flag": "true or false"}


def _ok(check, value) -> bool:
    if isinstance(check, tuple):
        return value in check
    whole = isinstance(value, int) and not isinstance(value, bool)
    number = whole or isinstance(value, float)
    return {"count": whole and value >= 1, "index": whole and value >= 0,
            "positive": number and value > 0, "nonneg": number and value >= 0,
            "unit": number and 0 < value <= 1, "closed_unit": number and 0 <= value <= 1,
            "flag": isinstance(value, bool)}[check]


def check_node(node: DictConfig, prefix: str, schema: type, where: str = "",
               elsewhere: frozenset = frozenset()) -> None:
    """Every key of ``node`` is a field of ``schema``, and every value is what its field's check
    allows; a ConfigError names the first that is not (``where``: the file that sets it).

    A key in ``elsewhere`` (a setting of another option of the group) passes unread: one sweep's
    ``++learner.epochs=1`` reaches its PPO jobs, and its Q-learning jobs, which have no epochs,
    ignore it. A key that is no option's setting is a misspelling."""
    fields = {f.name: f for f in dataclasses.fields(schema)}
    unknown = sorted(set(node) - set(fields) - elsewhere - {"plugin"})
    if unknown:
        near = difflib.get_close_matches(unknown[0], sorted(fields), n=2, cutoff=0.6)
        raise ConfigError(f"{prefix}.{unknown[0]} is not a setting of {prefix}"
                          + (f"; did you mean {' or '.join(f'{prefix}.{n}' for n in near)}?" if near else "")
                          + f" (its settings: {', '.join(sorted(fields))}){where}")
    types = typing.get_type_hints(schema)
    for name, f in fields.items():
        if name not in node:
            continue
        value = OmegaConf.select(node, name, throw_on_missing=False)
        if dataclasses.is_dataclass(types.get(name)):
            if not isinstance(value, DictConfig):
                raise ConfigError(f"{prefix}.{name} must be a mapping of its settings "
                                  f"({', '.join(x.name for x in dataclasses.fields(types[name]))}), got {value!r}{where}")
            check_node(value, f"{prefix}.{name}", types[name], where)
            continue
        check = f.metadata.get("check")
        if check is None or value is None or _ok(check, value):
            continue
        want = f"one of {', '.join(check)}" if isinstance(check, tuple) else _WANT[check]
        hint = f.metadata.get("hint", "")
        hint = f" ({hint})" if hint and not hint.startswith(" ") else hint
        raise ConfigError(f"{prefix}.{name} must be {want}, got {value!r}{hint}{where}")


def validate(cfg: DictConfig) -> None:
    """The run's config against the schemas: the run's own settings (seed, train, eval) and each
    section whose option has one."""
    seed = cfg.get("seed")
    if not _ok("index", seed):
        raise ConfigError(f"seed must be {_WANT['index']}, got {seed!r}")
    check_node(cfg.train, "train", TrainSchema)
    check_node(cfg.eval, "eval", EvalSchema)
    for (section, option), schema in SCHEMAS.items():
        node = cfg.get(section)
        if not isinstance(node, DictConfig) or (option is not None and node.get("name") != option):
            continue
        check_node(node, section, schema, f" (conf/{section}/{node.get('name')}.yaml)", settings_of(section))


def settings_of(section: str) -> frozenset:
    """The settings of every option of ``section`` that has a schema."""
    return frozenset(f.name for (s, _), schema in SCHEMAS.items() if s == section
                     for f in dataclasses.fields(schema))
