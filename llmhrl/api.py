"""The Python API beside the CLI: ``llmhrl.train(overrides=[...])`` is ``llmhrl train ...`` in a
script or a notebook, with the same config groups, checks, run directory and resume.

    import llmhrl

    result = llmhrl.train(["env=minigrid", "method=llmxhrl", "train.env_steps=3000"])
    result["success_rate"], result["run_dir"]

    cfg = llmhrl.compose(["task=key_corridor_v0"])   # the config a run would train, unrun

One run per call (a sweep is ``llmhrl train -m``). ``config_dir`` adds a directory of the user's
own config options, as ``llmhrl train --config-dir`` does; a ``plugin:`` module of theirs is
imported with the current directory on the path, as on the command line.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from omegaconf import DictConfig, OmegaConf, open_dict


def _hydra_compose(overrides: Sequence[str], config_dir: str | Path | None, hydra_config: bool) -> DictConfig:
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    from llmhrl.runner import resolvers  # noqa: F401  (the config's resolvers)
    from llmhrl.runner.conf import CONF_DIR

    overrides = list(overrides)
    if config_dir is not None:
        path = Path(config_dir).expanduser().resolve()
        if not path.is_dir():
            raise NotADirectoryError(f"config_dir={config_dir} is not a directory (a directory of "
                                     f"config groups: env/, task/, prior/, ...)")
        overrides.append(f"hydra.searchpath=[file://{path}]")
    with initialize_config_dir(CONF_DIR, version_base="1.3"):
        return hydra_compose("config", overrides=overrides, return_hydra_config=hydra_config)


def compose(overrides: Sequence[str] = (), config_dir: str | Path | None = None) -> DictConfig:
    """The config that ``llmhrl train <overrides>`` would train (without Hydra's own section)."""
    return _hydra_compose(overrides, config_dir, hydra_config=False)


def train(overrides: Sequence[str] = (), out: str | Path | None = None,
          config_dir: str | Path | None = None) -> dict:
    """Train one run, as ``llmhrl train <overrides>`` does, and return its evaluation (the
    contents of ``eval.json``, with ``run_dir`` added).

    ``out`` is the run directory; by default the CLI's, ``runs/<task>/<method>/<prior>/seed<seed>``
    under the current directory. A finished run is not trained again (its result is returned) and
    an interrupted one resumes, as on the command line. A bad setting raises before anything is
    built: Hydra's own error for an unknown group option or key, ``llmhrl.errors.UserError`` (its
    message names the fix) for the rest."""
    if isinstance(overrides, str):
        raise TypeError("overrides is a list of strings, e.g. ['env=minigrid', 'method=llmxhrl']")
    cfg = _hydra_compose(overrides, config_dir, hydra_config=True)
    run = Path(out) if out is not None else Path(OmegaConf.select(cfg, "hydra.run.dir"))
    with open_dict(cfg):
        del cfg["hydra"]
    from llmhrl.runner import build

    build.check(cfg)
    from llmhrl.runner.train import train as train_run

    result = train_run(cfg, run.resolve(), checked=True)
    return {**result, "run_dir": str(run.resolve())}
