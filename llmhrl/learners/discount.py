"""How a high-level transition is discounted: ``learner.discount`` (the paper does not fix it).

A high-level transition is one option (skill) that ran ``k`` primitive steps. Its reward ``R`` is
the option's own reward, discounted within the option per primitive step by ``gamma`` (the
option env computes it). The value of the state the option ends in is then discounted by

- ``smdp``: ``gamma ** k``, the options framework's SMDP discount (Sutton, Precup & Singh 1999):
  ``gamma`` is per primitive step, so a success 50 primitive steps away is worth ``0.99**50 =
  0.61`` of its reward however few decisions reach it;
- ``decision``: ``gamma``, one discount per high-level decision, as a standard PPO over the
  option env (one env step per decision) discounts it: ``gamma`` is then per decision.

One function serves every learner (GAE, V-trace, the Q target), so the modes mean the same in
each.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the config checks read DISCOUNTS before torch is imported
    import torch

DISCOUNTS = ("smdp", "decision")


def check_discount(mode: str) -> str:
    if mode not in DISCOUNTS:
        raise ValueError(f"learner.discount must be one of {', '.join(DISCOUNTS)}, got {mode!r}")
    return mode


def transition_discount(gamma: float, duration: torch.Tensor, mode: str) -> torch.Tensor:
    """The discount of each transition's next value: ``gamma ** duration`` (smdp) or ``gamma``
    (decision), as a float tensor of ``duration``'s shape."""
    if check_discount(mode) == "decision":
        import torch

        return torch.full(duration.shape, float(gamma), dtype=torch.float32, device=duration.device)
    return gamma ** duration.float()


def option_discount(gamma: float, duration: int, mode: str) -> float:
    """:func:`transition_discount` of one transition (the tabular learner's)."""
    return float(gamma) if check_discount(mode) == "decision" else float(gamma) ** int(duration)
