"""Metric loggers: metrics.jsonl is always written; wandb is optional (offline by default)."""

from __future__ import annotations

import os
import uuid
from pathlib import Path

from omegaconf import DictConfig, OmegaConf


class NullLogger:
    def log(self, row: dict) -> None:
        pass

    def finish(self) -> None:
        pass


class WandbLogger:
    def __init__(self, cfg: DictConfig, out: Path):
        import wandb

        self.wandb = wandb
        group, name = run_names(cfg)
        # a resumed run goes on logging into its wandb run (the id is kept in the run directory),
        # not into a second run holding only the steps after the restart
        id_file = out / "wandb_run_id"
        run_id = id_file.read_text().strip() if id_file.exists() else uuid.uuid4().hex[:8]
        id_file.write_text(run_id)
        self.run = wandb.init(project=cfg.logger.project, mode=wandb_mode(cfg.logger.mode), dir=str(out),
                              config=OmegaConf.to_container(cfg, resolve=True), id=run_id,
                              resume="allow", group=group, name=name,
                              reinit="finish_previous")  # a sweep's jobs in one process: one run each

    def log(self, row: dict) -> None:
        self.run.log({k: v for k, v in row.items() if isinstance(v, (int, float))})

    def finish(self) -> None:
        self.run.finish()  # the basic launcher runs every job in one process


WANDB_MODES = ("auto", "offline", "online", "disabled")


def wandb_mode(mode: str) -> str:
    """``auto``: online only when the user is logged in to wandb, else offline."""
    if mode != "auto":
        return mode
    if os.environ.get("WANDB_MODE"):
        return os.environ["WANDB_MODE"]
    if os.environ.get("WANDB_API_KEY"):
        return "online"
    netrc = Path(os.environ.get("NETRC", Path.home() / ".netrc"))
    try:
        return "online" if "api.wandb.ai" in netrc.read_text() else "offline"
    except OSError:
        return "offline"


def run_names(cfg: DictConfig) -> tuple[str | None, str]:
    """(group, name) of a run: a sweep's runs are grouped by the sweep directory and named by
    their overrides (``task=unlock_reach,method=vanilla,seed=1``); a single run has no group."""
    default = f"{cfg.task.name}-{cfg.method.name}-s{cfg.seed}"
    try:
        from hydra.core.hydra_config import HydraConfig
        from hydra.types import RunMode

        hc = HydraConfig.get()
    except (ImportError, ValueError):
        return None, default
    if hc.mode != RunMode.MULTIRUN:
        return None, default
    return Path(hc.sweep.dir).name, hc.job.override_dirname or default


def make_logger(cfg: DictConfig, out: Path):
    if cfg.logger.name == "wandb":
        return WandbLogger(cfg, out)
    return NullLogger()
