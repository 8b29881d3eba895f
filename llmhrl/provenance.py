"""Which code produced a result: recorded in every run's eval.json and on generated pages."""

from __future__ import annotations

import functools
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@functools.lru_cache(maxsize=4)
def code_version(path: Path = ROOT) -> str:
    """``<commit>`` (``+dirty`` with uncommitted changes to tracked files) of the checkout at
    ``path``, else the installed package's version (an install from a wheel: its directory is no
    checkout, even where a virtualenv inside some git repository holds it)."""
    if not (Path(path) / "pyproject.toml").is_file():
        return _installed()
    try:
        sha = subprocess.run(["git", "-C", str(path), "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True, check=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(path), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=True, timeout=10).stdout.strip()
        return sha + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return _installed()


def _installed() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"llmhrl {version('llmhrl')}"
    except PackageNotFoundError:
        return "unknown"
