"""Environments and their tasks.

Every task is a registered gymnasium environment that exposes, on its unwrapped instance:

- ``goal_text``: the language goal ``l_goal_inst`` of the current episode;
- ``success``: whether the task has been completed;
- ``goal_texts()`` (a classmethod): every goal text the task can produce;
- ``oracle_subtask()``: the skill description a perfect planner would issue now (used by the
  simulated prior and the oracle baseline; never by a learner);
- optionally ``caption()``: the state as text, which the prior's question then includes.

Environments know nothing of skills' implementations, priors or learners.
"""

from __future__ import annotations

import gymnasium as gym

# task name -> (gymnasium id, entry point)
TASKS: dict[str, tuple[str, str]] = {
    "unlock_reach": ("llmhrl/UnlockReach-v0", "llmhrl.envs.minigrid.unlock_reach:UnlockReachEnv"),
    "key_corridor_v0": ("llmhrl/KeyCorridorV0-v0", "llmhrl.envs.minigrid.key_corridor:KeyCorridorV0Env"),
    "key_corridor_v1": ("llmhrl/KeyCorridorV1-v0", "llmhrl.envs.minigrid.key_corridor:KeyCorridorV1Env"),
    "make_wood_pickaxe": ("llmhrl/CrafterMakeWoodPickaxe-v0", "llmhrl.envs.crafter.tasks:MakeWoodPickaxeEnv"),
    "get_stone": ("llmhrl/CrafterGetStone-v0", "llmhrl.envs.crafter.tasks:GetStoneEnv"),
    "make_stone_pickaxe": ("llmhrl/CrafterMakeStonePickaxe-v0", "llmhrl.envs.crafter.tasks:MakeStonePickaxeEnv"),
    "battle": ("llmhrl/SkillHackBattle-v0", "llmhrl.envs.skillhack.tasks:BattleEnv"),
    "frozen_lava_cross": ("llmhrl/SkillHackFrozenLavaCross-v0", "llmhrl.envs.skillhack.tasks:FrozenLavaCrossEnv"),
    "desk_cleanup": ("llmhrl/UArmDeskCleanUp-v0", "llmhrl.envs.uarm.blocks:DeskCleanUpEnv"),
    "swap_blocks": ("llmhrl/UArmSwapBlocks-v0", "llmhrl.envs.uarm.blocks:SwapBlocksEnv"),
}


# task name -> env family, for tasks added from outside llmhrl (:func:`add_task`); llmhrl's own
# tasks live in llmhrl/envs/<family>/
_FAMILY: dict[str, str] = {}


def add_task(name: str, entry_point: str, env: str, env_id: str | None = None) -> None:
    """Add task ``name`` of env family ``env``: a gymnasium env given as ``module:Class``
    (:func:`llmhrl.registry.task` is the way a user's module calls it)."""
    if ":" not in entry_point:
        raise ValueError(f"task {name!r}: entry_point must be 'module:Class', got {entry_point!r}")
    env_id = env_id or f"llmhrl_user/{name}-v0"
    TASKS[name] = (env_id, entry_point)
    _FAMILY[name] = env
    if env_id in gym.registry:
        del gym.registry[env_id]
    gym.register(id=env_id, entry_point=entry_point)


def _known(name: str) -> str:
    if name not in TASKS:
        raise ValueError(f"unknown task {name!r}; known tasks: {', '.join(sorted(TASKS))}")
    return name


def task_env(name: str) -> str:
    """The environment family of a task: ``minigrid``, ``crafter``, ``skillhack`` or ``uarm``;
    an unknown name fails with the valid list."""
    return _FAMILY.get(name) or TASKS[_known(name)][1].split(".")[2]


def register_all() -> None:
    """Register every task with gymnasium (idempotent)."""
    for env_id, entry in TASKS.values():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry)


def make_task(name: str, **kwargs) -> gym.Env:
    """Build the registered environment of task ``name``; unknown names fail with the valid list."""
    register_all()
    return gym.make(TASKS[_known(name)][0], disable_env_checker=True, **kwargs)


register_all()
