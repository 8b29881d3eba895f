"""Metric loggers: metrics.jsonl is always written; wandb is optional (offline by default)."""

from __future__ import annotations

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
        self.run = wandb.init(project=cfg.logger.project, mode=cfg.logger.mode, dir=str(out),
                              config=OmegaConf.to_container(cfg, resolve=True),
                              name=f"{cfg.task.name}-{cfg.method.name}-s{cfg.seed}", reinit=True)

    def log(self, row: dict) -> None:
        self.run.log({k: v for k, v in row.items() if isinstance(v, (int, float))})

    def finish(self) -> None:
        self.run.finish()  # the basic launcher runs every job in one process


def make_logger(cfg: DictConfig, out: Path):
    if cfg.logger.name == "wandb":
        return WandbLogger(cfg, out)
    return NullLogger()
