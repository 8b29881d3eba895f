"""Every MiniGrid task: registered, seeded (same seed, same episode), solvable by its oracle
plan (Crafter's tasks: tests/test_crafter.py)."""

import numpy as np
import pytest

from llmhrl.envs import TASKS, make_task, task_env
from llmhrl.skills.minigrid import minigrid_skills
from llmhrl.skills.option_env import OptionEnv

MINIGRID = sorted(t for t in TASKS if task_env(t) == "minigrid")


@pytest.mark.parametrize("task", MINIGRID)
def test_same_seed_same_episode(task):
    a, b = make_task(task), make_task(task)
    rng = np.random.default_rng(0)
    actions = rng.integers(0, 7, size=60)
    for seed in range(5):
        oa, ia = a.reset(seed=seed)
        ob, ib = b.reset(seed=seed)
        assert ia["goal"] == ib["goal"]
        assert np.array_equal(oa["image"], ob["image"])
        for act in actions:
            ra = a.step(int(act))
            rb = b.step(int(act))
            assert np.array_equal(ra[0]["image"], rb[0]["image"]) and ra[1:4] == rb[1:4]


@pytest.mark.parametrize("task", MINIGRID)
def test_seeds_differ_and_grid_is_full(task):
    env = make_task(task)
    goals = {env.reset(seed=s)[1]["goal"] for s in range(10)}
    assert len(goals) > 3
    obs, _ = env.reset(seed=0)
    assert obs["image"].shape == (13, 13, 3)
    assert (obs["image"][..., 0] == 10).sum() == 1  # the agent is in the grid


@pytest.mark.parametrize("task", MINIGRID)
def test_oracle_plan_solves_every_layout(task):
    env = OptionEnv(make_task(task), minigrid_skills())
    for seed in range(40):
        env.reset(seed=seed)
        for _ in range(8):
            _, r, term, trunc, info = env.step(env.library.index[env.unwrapped.oracle_subtask()])
            if term or trunc:
                break
        assert info["success"] and r > 0, (task, seed, env.goal)


def test_goal_texts_follow_the_paper():
    env = make_task("key_corridor_v1")
    env.reset(seed=1)
    goal = env.unwrapped.goal_text
    assert goal.startswith("pick up a ") and ", then open the " in goal and ", avoid the " in goal
    assert make_task("unlock_reach").reset(seed=0)[1]["goal"].startswith("open the locked ")


def test_defective_keys_do_not_open_the_door():
    env = OptionEnv(make_task("key_corridor_v1"), minigrid_skills())
    u = env.unwrapped
    for seed in range(20):
        env.reset(seed=seed)
        avoid = u.goal_text.split("avoid the ")[1].split(" doors")[0].split(" and ")[0]
        c = u.door.color
        lib = env.library.index
        assert env.step(lib[f"open:{avoid}:door"])[4]["status"] == "success"
        # the nearest reachable key is now the defective one behind the avoided door
        assert env.step(lib[f"pick:{c}:key"])[4]["status"] == "success"
        assert u.carrying.defective
        assert env.step(lib[f"unlock:{c}:door"])[4]["status"] == "failure"
        assert u.door.is_locked


@pytest.mark.parametrize("task", MINIGRID)
def test_fast_grid_encoding_matches_minigrid(task):
    env = OptionEnv(make_task(task), minigrid_skills())
    rng = np.random.default_rng(1)
    for seed in range(5):
        env.reset(seed=seed)
        for _ in range(30):
            _, _, term, trunc, _ = env.step(int(rng.integers(env.n_actions)))
            u = env.unwrapped
            assert np.array_equal(u._encode_grid(), u.grid.encode())
            if term or trunc:
                break


def test_import_llmhrl_registers_every_task_without_torch():
    """The ecosystem's habit (``import minigrid``): importing the package registers its ids,
    and nothing torch-heavy is imported until an environment is made."""
    import subprocess
    import sys

    code = ("import sys, gymnasium as gym, llmhrl\n"
            "assert 'torch' not in sys.modules, 'import llmhrl pulled in torch'\n"
            f"ids = {[v[0] for v in TASKS.values()]!r}\n"
            "missing = [i for i in ids if i not in gym.registry]\n"
            "assert not missing, missing\n"
            "env = gym.make('llmhrl/UnlockReach-v0')\n"
            "obs, info = env.reset(seed=0)\n"
            "print(info['goal'])\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "key" in r.stdout or "door" in r.stdout or "ball" in r.stdout, r.stdout


@pytest.mark.parametrize("task", sorted(TASKS))
def test_every_task_passes_gymnasiums_check_env(task):
    from gymnasium.utils.env_checker import check_env

    env = make_task(task)
    check_env(env.unwrapped, skip_render_check=True)
