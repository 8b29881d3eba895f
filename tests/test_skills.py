"""Each skill completes its sub-task where possible and reports failure where it is not."""

import pytest

from llmhrl.envs import make_task
from llmhrl.skills import SkillStatus
from llmhrl.skills.minigrid import minigrid_skills
from llmhrl.skills.option_env import OptionEnv


def _env(task="unlock_reach"):
    return OptionEnv(make_task(task), minigrid_skills())


def _objects(u):
    return [c for c in u.grid.grid if c is not None and c.type in ("ball", "box", "key")]


@pytest.mark.parametrize("seed", range(25))
def test_goto_and_pick_every_reachable_object(seed):
    env = _env("key_corridor_v0")
    env.reset(seed=seed)
    u = env.unwrapped
    reachable = [(o.color, o.type) for o in _objects(u) if o is not u.goal_obj]  # goal: locked in
    assert reachable
    for color, kind in reachable:
        env.reset(seed=seed)
        info = env.step(env.library.index[f"goto:{color}:{kind}"])[4]
        assert info["status"] == "success"
        assert u.grid.get(*u.front_pos).type == kind
        info = env.step(env.library.index[f"pick:{color}:{kind}"])[4]
        assert info["status"] == "success" and u.carrying.type == kind
        assert env.step(env.library.index["drop"])[4]["status"] == "success"
        assert u.carrying is None


@pytest.mark.parametrize("seed", range(25))
def test_unlock_needs_the_key(seed):
    env = _env()
    env.reset(seed=seed)
    u, lib = env.unwrapped, env.library.index
    c = u.door.color
    assert env.step(lib[f"unlock:{c}:door"])[4]["status"] == "failure"  # no key
    assert env.step(lib[f"open:{c}:door"])[4]["status"] == "failure"  # locked
    assert env.step(lib[f"goto:{u.goal_obj.color}:{u.goal_obj.type}"])[4]["status"] == "failure"
    assert env.step(lib[f"pick:{c}:key"])[4]["status"] == "success"
    other = next(o for o in _objects(u) if o.type != "key")
    assert env.step(lib[f"pick:{other.color}:{other.type}"])[4]["status"] == "failure"  # hands full
    assert env.step(lib[f"unlock:{c}:door"])[4]["status"] == "success" and u.door.is_open


@pytest.mark.parametrize("seed", range(15))
def test_open_door_and_box(seed):
    env = _env("key_corridor_v1")
    env.reset(seed=seed)
    u, lib = env.unwrapped, env.library.index
    closed = [d for d in u.doors.values() if not d.is_locked]
    for d in closed:
        assert env.step(lib[f"open:{d.color}:door"])[4]["status"] == "success" and d.is_open
        assert env.step(lib[f"open:{d.color}:door"])[4]["status"] == "failure"  # already open
    boxes = [o for o in _objects(u) if o.type == "box" and o is not u.goal_obj]
    for b in boxes:
        assert env.step(lib[f"open:{b.color}:box"])[4]["status"] == "success"
        assert b not in u.grid.grid


def test_every_skill_returns_a_status_in_budget():
    env = _env("key_corridor_v1")
    for seed in range(3):
        env.reset(seed=seed)
        for a in range(env.n_actions):
            _, _, term, trunc, info = env.step(a)
            assert info["status"] in {s.value for s in SkillStatus}
            assert 1 <= info["duration"] <= env.library[a].budget + 1
            if term or trunc:
                env.reset(seed=seed)


def test_descriptions_follow_the_paper():
    d = minigrid_skills().descriptions
    for s in ("pick:green:key", "unlock:green:door", "goto:blue:box", "open:red:box", "drop"):
        assert s in d
    assert len(d) == len(set(d))


def test_the_time_observation_counts_the_episode_limits_down():
    plain, timed = _env(), OptionEnv(make_task("unlock_reach"), minigrid_skills(), max_decisions=5, time_obs=True)
    assert "time" not in plain.observation_spec() and "time" not in plain.reset(seed=0)[0]
    assert timed.observation_spec()["time"] == ((2,), 6)
    timed.TIME_STEP_BUCKET = 2  # small enough that a few skills' steps show in the count
    obs, _ = timed.reset(seed=0)
    assert obs["time"].tolist() == [5, 0]
    steps, drop = 0, timed.library.index["drop"]
    goto = next(i for i, d in enumerate(timed.library.descriptions) if d.startswith("goto:"))
    for left in (4, 3, 2, 1, 0):
        obs, _, term, trunc, info = timed.step(goto if left % 2 else drop)
        steps += info["duration"]
        assert obs["time"].tolist() == [left, min(5, steps // 2)]
    assert trunc and not term and steps >= 4
    assert timed.reset(seed=1)[0]["time"].tolist() == [5, 0]  # a new episode starts the count again
