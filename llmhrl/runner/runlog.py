"""A run's own log, ``<run dir>/train.log``: what the run is, whether it resumed, its progress
and its result, so that a sweep job's directory says what happened in it.

Under Hydra the root logger writes to the job's ``train.log`` and to the console. The run's
lines (``llmhrl.run``) go to both; its progress lines go to the file only, since the console
already has the bar or the plain progress lines. Outside Hydra (a composed config in a test or a
notebook) the log opens ``train.log`` itself and closes it when the run ends.
"""

from __future__ import annotations

import logging
from pathlib import Path

FORMAT = "[%(asctime)s][%(name)s][%(levelname)s] - %(message)s"  # Hydra's job log format


class RunLog:
    """``info(msg)``: a line on the console and in the file, after the run's ``name``;
    ``progress(msg)``: the file only."""

    def __init__(self, out: Path, name: str = ""):
        self.prefix = f"{name}: " if name else ""
        path = (Path(out) / "train.log").resolve()
        self.log = logging.getLogger("llmhrl.run")
        self.log.setLevel(logging.INFO)
        self._progress = logging.getLogger("llmhrl.run.progress")
        self._progress.setLevel(logging.INFO)
        self._progress.propagate = False
        root = logging.getLogger()
        files = [h for h in root.handlers
                 if isinstance(h, logging.FileHandler) and Path(h.baseFilename).resolve() == path]
        self._owned = None
        if not files:  # not a Hydra job writing this directory's log
            self._owned = logging.FileHandler(path)
            self._owned.setFormatter(logging.Formatter(FORMAT))
            files = [self._owned]
            self.log.propagate = False
            self.log.handlers = [self._owned]
        else:
            self.log.propagate = True
            self.log.handlers = []
        self._progress.handlers = list(files)

    def info(self, msg: str) -> None:
        self.log.info(self.prefix + msg)

    def warning(self, msg: str) -> None:
        self.log.warning(self.prefix + msg)

    def error(self, msg: str) -> None:
        self.log.error(self.prefix + msg)

    def progress(self, msg: str) -> None:
        self._progress.info(msg)

    def close(self) -> None:
        if self._owned is not None:
            self._owned.close()
            for lg in (self.log, self._progress):
                lg.handlers = []
            self.log.propagate = True
            self._owned = None
