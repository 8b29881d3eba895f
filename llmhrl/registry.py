"""Names -> makers of the parts a run is built from: tasks, skill libraries, priors and learners.

llmhrl's own parts are registered in :mod:`llmhrl.runner.parts`; a user's module adds its own with
the same decorators, and the run's config names that module, so nothing in llmhrl is edited::

    from llmhrl import registry

    registry.task("corridor", "my_tasks.corridor:CorridorEnv", env="corridor")

    @registry.skills("corridor")                 # the planner skills of env=corridor
    def corridor_skills(cfg):
        return SkillLibrary([...], noop_action=0)

    @registry.prior("rule")                      # prior=rule (a conf/prior/rule.yaml of the user's)
    def rule_prior(cfg):
        return RulePrior()

A config names the module that registers its parts with a ``plugin:`` key in its group's YAML
(``plugin: my_tasks`` in ``env/corridor.yaml``): a module name, imported with the current
directory on the path, or a ``.py`` file. Installed packages may instead declare an entry point
in the group ``llmhrl.plugins``; every such module is imported before a run is built.

Each maker takes the run's config (an ``omegaconf.DictConfig``); a learner's maker takes
``(cfg, env, device)`` as well. Registering a name twice replaces the first maker (a plugin may
override a built-in part); :func:`names` lists what is registered.
"""

from __future__ import annotations

import difflib
import importlib
import importlib.util
import sys
from collections.abc import Callable
from pathlib import Path

from llmhrl.errors import UserError


class UnknownPart(UserError, ValueError):
    """A config names a part that no module registered; the message lists what is."""


KINDS = ("skills", "prior", "learner")
_MAKERS: dict[str, dict[str, Callable]] = {k: {} for k in KINDS}


def _add(kind: str, name: str, maker: Callable | None):
    def put(fn: Callable) -> Callable:
        _MAKERS[kind][name] = fn
        return fn

    return put if maker is None else put(maker)


def skills(env: str, library: str = "planner", maker: Callable | None = None):
    """Register the skill library ``skills=<library>`` of ``env=<env>``: ``maker(cfg) -> SkillLibrary``."""
    return _add("skills", f"{env}/{library}", maker)


def prior(name: str, maker: Callable | None = None):
    """Register ``prior=<name>``: ``maker(cfg) -> PriorProvider`` (``cfg.prior`` holds its settings)."""
    return _add("prior", name, maker)


def learner(name: str, maker: Callable | None = None):
    """Register ``learner=<name>``: ``maker(cfg, env, device)`` -> a learner with PPOLearner's interface."""
    return _add("learner", name, maker)


def task(name: str, entry_point: str, env: str, env_id: str | None = None) -> None:
    """Register ``task=<name>`` of ``env=<env>``: a gymnasium env class given as ``module:Class``
    (the interface of :mod:`llmhrl.envs`: ``goal_text``, ``success``, ``goal_texts()``,
    ``oracle_subtask()``, ``tokenize()`` and ``vocab``)."""
    from llmhrl.envs import add_task

    add_task(name, entry_point, env, env_id)


def _builtins() -> None:
    """llmhrl's own parts, registered on first use (a fresh process, e.g. an IMPALA actor, has
    imported none of the runner)."""
    import llmhrl.runner.parts  # noqa: F401


def names(kind: str) -> list[str]:
    _builtins()
    return sorted(_MAKERS[kind])


def get(kind: str, name: str, what: str, hint: str = "") -> Callable:
    """The maker registered as ``name``, else an error that lists the registered names."""
    _builtins()
    try:
        return _MAKERS[kind][name]
    except KeyError:
        known = names(kind)
        near = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
        raise UnknownPart(f"unknown {what} {name!r}" + (f" (did you mean {near[0]!r}?)" if near else "")
                          + f"; registered: {', '.join(known)}" + hint) from None


_LOADED: set[str] = set()
SECTIONS = ("env", "task", "skills", "prior", "learner", "method")


def load_plugins(cfg=None) -> None:
    """Import every module that registers parts: the entry points of group ``llmhrl.plugins``,
    and each ``plugin:`` that the config's sections name (a string or a list). Idempotent."""
    from importlib.metadata import entry_points

    for ep in entry_points(group="llmhrl.plugins"):
        if f"ep:{ep.value}" not in _LOADED:
            _LOADED.add(f"ep:{ep.value}")
            ep.load()
    if cfg is None:
        return
    from omegaconf import OmegaConf

    for section in SECTIONS:
        spec = OmegaConf.select(cfg, f"{section}.plugin", default=None)
        for module in ([spec] if isinstance(spec, str) else list(spec or [])):
            _import(str(module), f"{section}.plugin")


def _import(spec: str, key: str) -> None:
    if spec in _LOADED:
        return
    try:
        if spec.endswith(".py"):
            path = Path(spec).expanduser().resolve()
            if not path.is_file():
                raise FileNotFoundError(path)
            mod_name = f"llmhrl_plugin_{path.stem}"
            loader = importlib.util.spec_from_file_location(mod_name, path)
            module = importlib.util.module_from_spec(loader)
            sys.modules[mod_name] = module
            loader.loader.exec_module(module)
        else:
            if "" not in sys.path and str(Path.cwd()) not in sys.path:
                sys.path.insert(0, str(Path.cwd()))  # a module beside the user's configs
            importlib.import_module(spec)
    except (ImportError, FileNotFoundError) as e:
        raise UnknownPart(f"{key}={spec} cannot be imported ({e}): give a module on the Python path "
                          f"(run from its directory, or set PYTHONPATH) or the path of a .py file") from None
    _LOADED.add(spec)
