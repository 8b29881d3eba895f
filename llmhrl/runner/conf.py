"""Where the Hydra config groups live (``conf/`` at the top of the checkout)."""

from pathlib import Path

CONF_DIR = str(Path(__file__).resolve().parents[2] / "conf")
