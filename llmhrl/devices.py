"""Where torch computes: ``auto`` (a GPU where torch sees one), ``cpu`` or ``cuda``.

Used by ``train.device`` (the high-level learner) and ``prior.device`` (a local LLM prior)."""

from __future__ import annotations


def resolve_device(device: str, setting: str = "device") -> str:
    """``auto``: ``cuda`` where torch sees a GPU, else ``cpu``; ``cuda`` without one is an error
    that names ``setting`` and the fix."""
    import torch

    device = str(device)
    if device == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if device == "cuda" and not torch.cuda.is_available():
        raise ValueError(f"{setting}=cuda but torch sees no GPU; use {setting}=auto or {setting}=cpu")
    if device not in ("cpu", "cuda"):
        raise ValueError(f"{setting} must be auto, cpu or cuda, got {device!r}")
    return device


def check_device(device: str, setting: str = "device") -> None:
    """The errors of :func:`resolve_device`, without importing torch where none can occur
    (``auto`` and ``cpu``): a config check runs before torch is imported."""
    if str(device) not in ("auto", "cpu"):
        resolve_device(device, setting)
