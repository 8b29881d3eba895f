"""Learned MiniGrid skills: the shipped weights, a tiny pretraining, and the skill interface
contract that planner and learned skills share."""

import copy
import json
import pickle
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch
from tests.conftest import TINY, make_cfg

from llmhrl.envs import make_task
from llmhrl.errors import CheckpointMismatch
from llmhrl.runner import build
from llmhrl.runner.pretrain import _learner, evaluate_type, export, pretrain
from llmhrl.skills.base import SkillStatus, run_skill
from llmhrl.skills.learned import (HALF, SKILL_TYPES, FrozenPolicy, LearnedSkill, LoopEscape,
                                   learned_minigrid_skills, load_policies, skill_obs, skill_view, weights_dir)
from llmhrl.skills.minigrid import PICKUP, TOGGLE, find, minigrid_skills

PRETRAIN_TINY = ["skills=learned", "skills.pretrain.env_steps=1024", "skills.pretrain.learner.num_envs=4",
                 "skills.pretrain.learner.rollout_len=64", "skills.pretrain.learner.minibatch_size=128",
                 "skills.pretrain.learner.epochs=1", "skills.pretrain.eval_episodes=5",
                 "skills.pretrain.init_from=null", "skills.pretrain.finetune.types=[]", "train.checkpoint_every=1",
                 "train.torch_threads=1"]


def _env(task="key_corridor_v1", seed=3):
    env = make_task(task).unwrapped
    env.reset(seed=seed)
    return env


# -- observation ---------------------------------------------------------------------------
@pytest.mark.parametrize("d", range(4))
def test_view_is_egocentric(d):
    """Whatever the agent's direction, the cell it faces is the cell above the view's centre,
    and the agent's own cell is the centre."""
    env = _env()
    env.agent_dir = d
    fx, fy = env.front_pos
    v = skill_view(env, {(int(fx), int(fy))})
    assert np.argwhere(v[..., 1] == 1).tolist() == [[HALF, HALF - 1]]
    ax, ay = env.agent_pos
    v = skill_view(env, {(int(ax), int(ay))})
    assert np.argwhere(v[..., 1] == 1).tolist() == [[HALF, HALF]]


def test_view_marks_only_the_skills_targets():
    env = _env()
    obs = skill_obs(env, SKILL_TYPES["unlock"].make(env.door.color, "door"))
    assert obs["view"][..., 1].sum() == 1  # one locked door
    assert obs["view"][..., 2].max() == 2  # its state channel says locked
    none = skill_obs(env, SKILL_TYPES["goto"].make("purple", "ball"))["view"][..., 1].sum()
    n_balls = sum(1 for c in env.grid.grid if c is not None and c.type == "ball" and c.color == "purple")
    assert none == n_balls


def test_frozen_forward_matches_the_trained_network():
    """The numpy forward of the exported arrays gives the PPO actor's logits."""
    cfg = make_cfg(*PRETRAIN_TINY)
    torch.manual_seed(0)
    learner = _learner(cfg, 4)
    with torch.no_grad():
        for p in learner.common.parameters():
            p.add_(0.1 * torch.randn_like(p))
    policy = FrozenPolicy({k: v.astype(np.float32) for k, v in export(learner).items()}, {})
    env = _env()
    obs = skill_obs(env, SKILL_TYPES["pick"].make("red", "key"))
    td = learner.obs_td([obs])
    td["prior_bias"] = torch.zeros(1, 4)
    expect = learner.logits(td)[0].numpy()
    np.testing.assert_allclose(policy.logits(obs), expect, atol=2e-2)  # float16 storage


# -- shipped weights -----------------------------------------------------------------------
def test_shipped_weights_load_with_their_measurements():
    policies = load_policies()
    assert set(policies) == set(SKILL_TYPES)
    total = 0
    for name, pol in policies.items():
        m = pol.meta
        assert m["skill_type"] == name and m["env"] == "minigrid"
        assert m["learned_success"] >= 0.9, (name, m["learned_success"])
        assert m["eval_episodes"] >= 200 and m["train_env_steps"] > 0 and "retrain" in m
        total += (weights_dir() / f"{name}.npz").stat().st_size
    assert total < 8e6  # small enough to ship


@pytest.mark.parametrize("name", list(SKILL_TYPES))
def test_shipped_skill_succeeds_on_fresh_episodes(name):
    """A fresh sample of sub-task episodes (not those the shipped success rate was measured
    on) with the shipped policy."""
    cfg = make_cfg("skills=learned")
    r = evaluate_type(cfg, name, load_policies()[name], episodes=60, seed=7)
    assert r["planner_success"] == 1.0
    assert r["learned_success"] >= 0.85, r


# -- the skill interface contract ----------------------------------------------------------
def _libraries():
    return {"planner": minigrid_skills(), "learned": learned_minigrid_skills(sample=True)}  # as skills=learned runs


def test_learned_library_replaces_the_planner_one_by_one():
    lib = _libraries()
    assert lib["learned"].descriptions == lib["planner"].descriptions
    assert lib["learned"].noop_action == lib["planner"].noop_action


@pytest.mark.parametrize("kind", ["planner", "learned"])
def test_wrong_state_fails_at_once(kind):
    """Both kinds report a skill that cannot apply as FAILURE before acting."""
    lib = _libraries()[kind]
    env = _env("unlock_reach", 0)
    color = env.door.color
    absent = next(f"goto:{c}:{o}" for c in ("red", "green", "blue", "purple", "yellow", "grey")
                  for o in ("ball", "box", "key")
                  if not any(x is not None and x.type == o and x.color == c for x in env.grid.grid))
    goal = env.goal_obj  # behind the locked door: no path reaches it
    locked_away = f"goto:{goal.color}:{goal.type}"
    for desc in (f"unlock:{color}:door", absent, locked_away):  # no key in hand; no such object
        skill = lib[lib.index[desc]]
        status, k = run_skill(skill, copy.deepcopy(env))
        assert (status, k) == (SkillStatus.FAILURE, 0), desc
    # hands full: a pick fails at once
    key_desc = f"pick:{color}:key"
    full = copy.deepcopy(env)
    assert run_skill(minigrid_skills()[minigrid_skills().index[key_desc]], full)[0] is SkillStatus.SUCCESS
    other = next(d for d in lib.descriptions if d.startswith("pick:") and d != key_desc)
    assert run_skill(lib[lib.index[other]], full) == (SkillStatus.FAILURE, 0)


@pytest.mark.parametrize("kind", ["planner", "learned"])
def test_oracle_plan_with_either_library(kind):
    """The oracle's sub-tasks, each run by the library's skill, solve the task; every skill
    acts with primitive actions of the env and ends with SUCCESS."""
    lib = _libraries()[kind]
    solved = 0
    for seed in range(10):
        env = _env("key_corridor_v0", 100 + seed)
        for _ in range(6):
            if env.success:
                break
            skill = lib[lib.index[env.oracle_subtask()]]
            skill.begin(env)
            for _k in range(skill.budget):
                a = skill.act(env)
                if isinstance(a, SkillStatus):
                    break
                assert a in range(env.action_space.n)
                env.step(a)
        solved += env.success
    assert solved >= (10 if kind == "planner" else 8)


def test_defective_key_fails_the_learned_unlock():
    """KeyCorridor v1: a toggle with a defective key leaves the door locked; the learned skill
    reports FAILURE, as the planner skill does."""
    env = _env("key_corridor_v1", 5)
    color = env.door.color
    bad = next((x, y) for y in range(env.height) for x in range(env.width)
               if getattr(env.grid.get(x, y), "defective", False))
    env.grid.set(*bad, None)
    from llmhrl.envs.minigrid.base import CheckedKey

    env.carrying = CheckedKey(color, defective=True)
    lib = learned_minigrid_skills()
    skill = lib[lib.index[f"unlock:{color}:door"]]
    planner = minigrid_skills()
    p_status, _ = run_skill(planner[planner.index[f"unlock:{color}:door"]], copy.deepcopy(env))
    status, k = run_skill(skill, env)
    assert p_status is SkillStatus.FAILURE
    assert status is SkillStatus.FAILURE and 0 < k < skill.budget  # it tried the door, saw it stay locked


def test_library_pickles_by_reference():
    """Checkpoints hold where the frozen weights are, not a copy per skill and env."""
    lib = learned_minigrid_skills()
    blob = pickle.dumps(lib)
    assert len(blob) < 200_000
    again = pickle.loads(blob)
    assert again[0].policy is lib[0].policy  # one copy per process


def test_a_checkpoint_names_the_shipped_weights_relative_to_the_package(tmp_path):
    """A run resumes from another checkout (a removed worktree, another clone): the pickle names
    the shipped weights relative to the package, and a checkpoint of older code, which named
    them by absolute path, is read too."""
    lib = learned_minigrid_skills()
    blob = pickle.dumps(lib)
    assert b"shipped:minigrid/" in blob and str(weights_dir("minigrid")).encode() not in blob
    assert pickle.loads(blob)[0].policy is lib[0].policy
    gone = Path("/nowhere/clone/llmhrl/skills/weights/minigrid") / lib[0].policy.path.name
    assert FrozenPolicy.load(gone) is lib[0].policy


def test_resuming_on_changed_weights_is_refused(tmp_path):
    """Weights of a user's own directory are named by path and content hash: a checkpoint does
    not resume on weights retrained since, and names the fix; gone weights name the file."""
    src = weights_dir("minigrid")
    for f in src.glob("pick.*"):
        shutil.copy(f, tmp_path / f.name)
    policy = FrozenPolicy.load(tmp_path / "pick.npz")
    blob = pickle.dumps(policy)
    assert pickle.loads(blob) is policy
    arrays = dict(np.load(tmp_path / "pick.npz"))
    arrays["trunk.b"] = arrays["trunk.b"] + 1.0
    np.savez(tmp_path / "pick.npz", **arrays)
    with pytest.raises(CheckpointMismatch, match="changed since this checkpoint"):
        pickle.loads(blob)
    (tmp_path / "pick.npz").unlink()
    with pytest.raises(CheckpointMismatch, match="pick.npz, which is gone"):
        pickle.loads(blob)


# -- pretraining ---------------------------------------------------------------------------
def test_tiny_pretraining_end_to_end_and_resume(tmp_path):
    """Pretraining writes metrics, weights and their measurement; a pretraining continued
    from its checkpoint has the metrics of one that ran straight through."""
    cfg = make_cfg(*PRETRAIN_TINY, "skills.pretrain.env_steps=1024")
    meta = pretrain(cfg, "pick", tmp_path / "a", progress=False)
    assert (tmp_path / "a" / "pick.npz").exists() and (tmp_path / "a" / "pick.json").exists()
    assert meta["eval_episodes"] == 5 and 0.0 <= meta["learned_success"] <= 1.0
    assert meta["planner_success"] == 1.0
    FrozenPolicy.load(tmp_path / "a" / "pick.npz")
    # continue a (from its checkpoint) to 2048 steps; b runs straight to 2048
    cfg2 = make_cfg(*PRETRAIN_TINY, "skills.pretrain.env_steps=2048")
    (tmp_path / "a" / "pick.json").unlink()
    pretrain(cfg2, "pick", tmp_path / "a", progress=False)
    pretrain(cfg2, "pick", tmp_path / "b", progress=False)
    keys = ("env_steps", "episodes", "train_success", "loss_objective", "loss_critic", "entropy")
    rows = [[{k: r[k] for k in keys} for r in map(json.loads, (tmp_path / d / "metrics.jsonl").open())]
            for d in ("a", "b")]
    assert len(rows[0]) == 8 and rows[0] == rows[1]  # 2048 steps of 4 envs x 64


def test_skills_learned_only_for_minigrid():
    from llmhrl.errors import UserError

    cfg = make_cfg(*TINY, "env=skillhack", "task=battle", "skills=learned")
    with pytest.raises(UserError, match=r"unknown skill library 'skillhack/learned'.*registered: crafter/learned, "
                                        r".*minigrid/learned.*\(env=skillhack has skills=planner\)"):
        build.skill_library(cfg)


def test_missing_weights_name_the_fix(tmp_path):
    cfg = make_cfg(*TINY, "skills=learned", f"skills.weights={tmp_path}")
    with pytest.raises(build.ConfigError, match="llmhrl skills pretrain"):
        build.skill_library(cfg)


def test_actions_are_the_skill_types_own():
    assert PICKUP in SKILL_TYPES["pick"].actions and TOGGLE not in SKILL_TYPES["pick"].actions
    assert TOGGLE in SKILL_TYPES["unlock"].actions and len(SKILL_TYPES["goto"].actions) == 3


# -- Crafter ---------------------------------------------------------------------------------
CRAFTER_TINY = ["skills=learned", "env=crafter", "skills.pretrain.crafter.env_steps=512",
                "skills.pretrain.learner.num_envs=2", "skills.pretrain.learner.rollout_len=128",
                "skills.pretrain.learner.minibatch_size=128", "skills.pretrain.learner.epochs=1",
                "skills.pretrain.crafter.eval_episodes=3", "skills.pretrain.crafter.init_from=null",
                "skills.pretrain.crafter.steps.make_wood_pickaxe=512", "train.torch_threads=1"]


def test_crafter_learned_library_and_preconditions():
    from llmhrl.skills.crafter import crafter_skills
    from llmhrl.skills.learned_crafter import CRAFTER_SKILL_TYPES, LearnedCrafterSkill, learned_crafter_skills

    lib, planner = learned_crafter_skills(), crafter_skills()
    assert lib.descriptions == planner.descriptions
    learned = [s for s in lib.skills if isinstance(s, LearnedCrafterSkill)]
    assert sorted(s.description for s in learned) == sorted(t.description for t in CRAFTER_SKILL_TYPES.values())
    env = make_task("make_stone_pickaxe").unwrapped
    env.reset(seed=0)
    for desc in ("make wood pickaxe", "collect stone", "place table", "make stone pickaxe"):
        for library in (lib, planner):  # nothing in the inventory: both fail at once
            assert run_skill(library[library.index[desc]], copy.deepcopy(env)) == (SkillStatus.FAILURE, 0), desc
    status, k = run_skill(lib[lib.index["collect wood"]], env)
    assert status in (SkillStatus.SUCCESS, SkillStatus.BUDGET) and k > 0
    if status is SkillStatus.SUCCESS:
        assert env.inventory["wood"] >= 1


def test_crafter_compass_points_at_the_nearest_target():
    """A Crafter skill's ``target`` observation is the clipped offset to its nearest target cell
    (the same cell as the shaping distance's), "none" for place table; weights trained before
    it ignore the key."""
    from llmhrl.skills.crafter import _grid
    from llmhrl.skills.learned_crafter import (CRAFTER_SKILL_TYPES, NO_TARGET, TARGET_RANGE, crafter_obs,
                                               target_offset)

    env = make_task("make_stone_pickaxe").unwrapped
    env.reset(seed=3)
    stone = CRAFTER_SKILL_TYPES["collect_stone"]
    dx, dy = stone.nearest(env)
    px, py = env.player.pos
    assert _grid(env.world, ("stone",))[px + dx, py + dy]
    assert abs(dx) + abs(dy) - 1 == stone.distance(env)
    off = target_offset(env, stone)
    assert list(off) == [min(max(d, -TARGET_RANGE), TARGET_RANGE) + TARGET_RANGE for d in (dx, dy)]
    assert list(target_offset(env, CRAFTER_SKILL_TYPES["place_table"])) == [NO_TARGET, NO_TARGET]
    # no table in a fresh world: the make skills' compass says so
    assert list(crafter_obs(env, CRAFTER_SKILL_TYPES["make_wood_pickaxe"])["target"]) == [NO_TARGET, NO_TARGET]
    # a far target saturates at the range, on the side where it lies (every cell is to the left)
    env.player.pos = np.array([env.world.area[0] + 3 * TARGET_RANGE, py])
    assert target_offset(env, stone)[0] == 0


def test_crafter_fight_rule_hits_a_zombie_next_to_the_player():
    """With skills.fight (the default), a learned chain skill turns to a zombie next to the
    player and hits it, the faced one first; without one, or with fight=false, its policy acts."""
    from crafter import objects as crafter_objects

    from llmhrl.skills.crafter import ACTIONS, MOVES
    from llmhrl.skills.learned_crafter import fight_zombie, learned_crafter_skills

    env = make_task("make_stone_pickaxe").unwrapped
    env.reset(seed=0)
    world, player = env.world, env.player
    px, py = int(player.pos[0]), int(player.pos[1])
    assert fight_zombie(env) is None
    for d in ((1, 0), (0, 1)):  # clear two neighbouring cells
        cell = (px + d[0], py + d[1])
        if world[cell][1] is not None:
            world.remove(world[cell][1])
        world[cell] = "grass"
    player.facing = (0, -1)
    side = crafter_objects.Zombie(world, (px + 1, py), player)
    world.add(side)
    assert fight_zombie(env) == MOVES[(1, 0)]  # not faced: the move that turns towards it
    ahead = crafter_objects.Zombie(world, (px, py + 1), player)
    world.add(ahead)
    player.facing = (0, 1)
    assert fight_zombie(env) == ACTIONS["do"]  # the faced zombie first
    skill = learned_crafter_skills(fight=True)
    off = learned_crafter_skills(fight=False)
    i = skill.index["collect wood"]
    a, b = skill[i], off[i]
    a.begin(env), b.begin(env)
    assert a.act(env) == ACTIONS["do"]
    policy_actions = {b.act(env) for _ in range(30)}  # the policy's own, sampled
    assert policy_actions != {ACTIONS["do"]}
    assert build.skill_library(make_cfg("env=crafter", "skills=learned"))[i].fight
    assert not build.skill_library(make_cfg("env=crafter", "skills=learned", "skills.fight=false"))[i].fight


def test_crafter_shipped_weights_measured():
    policies = load_policies(env="crafter")
    for name, pol in policies.items():
        assert pol.meta["skill_type"] == name and pol.meta["env"] == "crafter"
        assert pol.meta["eval_episodes"] >= 100 and pol.meta["learned_success"] >= 0.8, (name, pol.meta)


def test_crafter_tiny_pretraining(tmp_path):
    cfg = make_cfg(*CRAFTER_TINY)
    meta = pretrain(cfg, "make_wood_pickaxe", tmp_path / "m", progress=False)
    assert meta["env"] == "crafter" and meta["eval_episodes"] == 3
    assert meta["planner_success"] == 1.0
    assert meta["retrain"].startswith("llmhrl skills pretrain env=crafter train.force=true")
    assert meta["code"] and meta["code"] != "unknown"  # the code that trained them
    rows = [json.loads(line) for line in (tmp_path / "m" / "metrics.jsonl").open()]
    assert 512 <= rows[-1]["env_steps"] < 1024  # the tiny budget, not a shipped type's


def test_cli_skills_eval_and_a_run_with_learned_skills(tmp_path):
    from tests.conftest import run_cli

    weights = tmp_path / "weights"
    weights.mkdir()
    for f in weights_dir().iterdir():  # a copy, so that --write leaves the shipped ones alone
        (weights / f.name).write_bytes(f.read_bytes())
    shipped = json.loads((weights / "goto.json").read_text())
    r = run_cli("skills", "eval", f"skills.weights={weights}", "skills.pretrain.types=[goto,unlock]",
                "--episodes", "20", "--write")
    assert r.returncode == 0, r.stderr[-2000:]
    rows = [line.split("|") for line in r.stdout.splitlines() if line.startswith("| goto") or line.startswith("| unlock")]
    assert len(rows) == 2
    for row in rows:
        assert 0.7 <= float(row[2]) <= 1.0 and float(row[4]) == 1.0  # learned, planner success
    written = json.loads((weights / "goto.json").read_text())
    assert written["eval_episodes"] == 20 and written["learned_success"] == float(rows[0][2])
    assert written["eval_settings"] == {"seed": 0, "sample": True, "escape": 1}
    assert written["pretrain_wall_s"] == shipped["pretrain_wall_s"] and written["config"] == shipped["config"]
    assert json.loads((weights / "pick.json").read_text()) == json.loads((weights_dir() / "pick.json").read_text())
    run = tmp_path / "run"
    train = ("train", *TINY, "skills=learned", f"skills.weights={weights}", "task=key_corridor_v0", "seed=1",
             f"hydra.run.dir={run}")
    r = run_cli(*train)
    assert r.returncode == 0, r.stderr[-2000:]
    ev = json.loads((run / "eval.json").read_text())
    assert ev["episodes"] == 3
    assert "name: learned" in (run / "config.yaml").read_text()
    # weights retrained under a run's checkpoint: the run does not resume on them, and says why
    (run / "eval.json").unlink()
    arrays = dict(np.load(weights / "goto.npz"))
    np.savez(weights / "goto.npz", **{k: v + 1 if k == "trunk.b" else v for k, v in arrays.items()})
    r = run_cli(*train)
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr[-2000:]
    assert f"Error: the learned-skill weights {weights / 'goto.npz'} changed since this checkpoint" in r.stderr
    assert "its checkpoint cannot resume here" in (run / "train.log").read_text()
    assert not (run / "eval.json").exists()


def test_cached_view_matches_a_fresh_one():
    """The view cached per grid version equals one built from scratch at every step of a
    learned skill's run, through pickups, toggles and moves."""
    env = _env("key_corridor_v0", 11)
    lib = learned_minigrid_skills()
    for _ in range(4):
        sub = env.oracle_subtask()
        skill = lib[lib.index[sub]]
        skill.begin(env)
        for _k in range(64):
            a = skill.act(env)
            if isinstance(a, SkillStatus):
                break
            cells = skill.spec.targets(env)
            cached = skill_view(env, cells)
            env.__dict__.pop("_llmhrl_canvas")
            np.testing.assert_array_equal(cached, skill_view(env, cells))
            env.step(a)


def test_init_from_a_type_or_a_mapping():
    from omegaconf import OmegaConf

    from llmhrl.runner.pretrain import _init_from

    one = OmegaConf.create({"init_from": "goto"})
    assert _init_from(one, "pick") == "goto" and _init_from(one, "goto") is None
    per = OmegaConf.create({"init_from": {"default": "collect_wood", "make_stone_pickaxe": "make_wood_pickaxe"}})
    assert _init_from(per, "make_stone_pickaxe") == "make_wood_pickaxe"
    assert _init_from(per, "place_table") == "collect_wood" and _init_from(per, "collect_wood") is None
    assert _init_from(OmegaConf.create({"init_from": None}), "pick") is None


def test_explored_prefixes_reach_states_off_the_oracles_plan():
    """With skills.pretrain.explore, sub-task starts include what an exploring high level does
    (a room the goal says to avoid opened, a defective key in hand); along the oracle's plan
    alone they never do. Unlock starts always hold a working key."""
    from llmhrl.runner.pretrain import sub_env

    def off_plan(explore, name, n=40):
        sub = sub_env(make_cfg("skills=learned", f"skills.pretrain.explore={explore}"), name)
        sub.tasks = ("key_corridor_v1",)
        count = 0
        for i in range(n):
            sub.reset(seed=i) if i == 0 else sub.reset()
            env = sub.env
            if name == "unlock":
                assert not getattr(env.carrying, "defective", True)
            avoided = set(env.avoided_colors())
            opened = any(d.is_open and d.color in avoided for d in env.doors.values())
            count += opened or getattr(env.carrying, "defective", False)
        return count

    assert off_plan(0.0, "goto") == 0
    assert off_plan(0.5, "goto") >= 4
    off_plan(0.5, "unlock", n=10)


def test_crafter_starts_with_zombies_and_the_damage_penalty():
    """skills.pretrain.crafter.zombies puts zombies near the player at a start; each health
    point lost costs damage_penalty on top of the manual reward."""
    from llmhrl.runner.pretrain import sub_env

    cfg = make_cfg(*CRAFTER_TINY, "skills.pretrain.crafter.zombies=1.0",
                   "skills.pretrain.crafter.damage_penalty=0.5", "skills.pretrain.shaping=0.0",
                   "skills.pretrain.crafter.shaping=0.0")
    def near(sub):  # zombies within 5 cells of the player
        env = sub.env
        return sum(1 for o in env.world._objects
                   if o is not None and type(o).__name__ == "Zombie" and max(abs(o.pos - env.player.pos)) <= 5)

    sub = sub_env(cfg, "collect_stone")
    sub.reset(seed=0)
    plain = sub_env(make_cfg(*CRAFTER_TINY, "skills.pretrain.crafter.zombies=0.0"), "collect_stone")
    plain.reset(seed=0)  # the same world and moves, without the placed zombies
    assert near(sub) >= near(plain) + 1
    env = sub.env
    env.player.health -= 2  # two points lost before the next step
    _, reward, *_ = sub.step(0)
    assert reward <= -1.0 + 1e-6  # 2 x 0.5, plus whatever the zombie did in that step


def test_crafter_night_starts_set_the_clock_and_spawn_the_dark_zombies():
    """skills.pretrain.crafter.night=1 starts every sub-task episode at a random time of
    Crafter's day (its daylight follows the clock), and in the dark the world's own balance has
    spawned zombies; night=0 keeps the oracle-plan starts in the morning, with none spawned."""
    from crafter import objects as crafter_objects

    from llmhrl.runner.pretrain import sub_env

    def starts(night):
        sub = sub_env(make_cfg(*CRAFTER_TINY, "skills.pretrain.crafter.zombies=0.0",
                               f"skills.pretrain.crafter.night={night}"), "collect_stone")
        out = []
        for i in range(12):
            sub.reset(seed=i)
            env = sub.env
            zombies = sum(isinstance(o, crafter_objects.Zombie) for o in env.world.objects)
            out.append((env.game.steps, env.world.daylight, zombies))
        return np.array(out, dtype=float)

    day, night = starts(0.0), starts(1.0)
    assert day[:, 0].max() < 120 and day[:, 1].min() > 0.8  # the oracle's prefix: morning
    assert night[:, 0].max() - night[:, 0].min() > 100  # clocks spread over the day
    dark = night[:, 1] < 0.5
    assert dark.sum() >= 2
    assert night[dark, 2].mean() > day[:, 2].mean() + 1  # the dark's spawned zombies

def test_crafter_defeat_reward_pays_each_zombie_defeated():
    """skills.pretrain.crafter.defeat_reward is paid on the step a zombie is defeated, once."""
    from crafter import objects as crafter_objects

    from llmhrl.runner.pretrain import sub_env
    from llmhrl.skills.crafter import ACTIONS

    def hit(reward):
        sub = sub_env(make_cfg(*CRAFTER_TINY, "skills.pretrain.crafter.zombies=0.0", "skills.pretrain.shaping=0.0",
                               "skills.pretrain.crafter.shaping=0.0", "skills.pretrain.crafter.damage_penalty=0.0",
                               f"skills.pretrain.crafter.defeat_reward={reward}"), "collect_stone")
        sub.reset(seed=3)
        env = sub.env
        world, player = env.world, env.player
        fx, fy = int(player.pos[0] + player.facing[0]), int(player.pos[1] + player.facing[1])
        if world[(fx, fy)][1] is not None:
            world.remove(world[(fx, fy)][1])
        world[(fx, fy)] = "grass"
        zombie = crafter_objects.Zombie(world, (fx, fy), player)
        zombie.health = 1  # one hit defeats it
        world.add(zombie)
        do = sub.stype.actions.index(ACTIONS["do"])
        _, first, *_ = sub.step(do)
        _, second, *_ = sub.step(do)
        return first, second, env.achievements["defeat_zombie"]

    (paid, after, n), (plain, _, _) = hit(0.5), hit(0.0)
    assert n == 1
    assert abs(paid - plain - 0.5) < 1e-9 and after < 0.5


# -- escaping a memoryless policy's cycles --------------------------------------------------
def test_loop_escape_heats_only_returns():
    esc = LoopEscape(1)
    assert [esc.temperature(p) for p in ("a", "b", "a", "a", "c")] == [1.0, 1.0, 2.0, 3.0, 1.0]
    esc.reset()
    assert esc.temperature("a") == 1.0
    off = LoopEscape(None)
    assert [off.temperature("a") for _ in range(3)] == [1.0, 1.0, 1.0]


class _Spinner:
    """A policy that always turns left (a four-pose cycle in place), as a frozen policy does
    where it is wrong."""

    def logits(self, obs):
        return np.array([4.0, 0.0, 0.0])  # LEFT, RIGHT, FORWARD of the goto type


@pytest.mark.parametrize("sample", [False, True])
def test_a_cycling_policy_escapes_only_with_escape_on(sample):
    env = _env("unlock_reach", 0)
    key = next(c for c in env.grid.grid if c is not None and c.type == "key")
    lib = minigrid_skills()
    spec = lib[lib.index[f"goto:{key.color}:key"]]
    spec.begin(env)
    assert spec.applies  # the planner reaches it
    results = {}
    for escape in (None, 1):
        skill = LearnedSkill(copy.deepcopy(spec), _Spinner(), sample=sample, seed=0, escape=escape)
        skill.budget = 400
        results[escape] = run_skill(skill, copy.deepcopy(env))[0]
    assert results[None] is SkillStatus.BUDGET
    assert results[1] is SkillStatus.SUCCESS


def test_escape_leaves_a_policy_that_does_not_cycle_alone():
    """The shipped goto policy, argmax: where it reaches its target without returning to a
    pose, the escape changes none of its actions."""
    pol = load_policies()["goto"]
    spec = minigrid_skills()[minigrid_skills().index["goto:yellow:ball"]]
    compared = 0
    for seed in range(12):
        env = _env("key_corridor_v0", seed)
        if not find(env, "ball", "yellow"):
            continue
        runs = {}
        for escape in (None, 1):
            skill = LearnedSkill(copy.deepcopy(spec), pol, sample=False, seed=0, escape=escape)
            e = copy.deepcopy(env)
            skill.begin(e)
            poses, status = [], None
            for _ in range(64):
                out = skill.act(e)
                if isinstance(out, SkillStatus):
                    status = out
                    break
                poses.append((tuple(int(v) for v in e.agent_pos), int(e.agent_dir), out))
                e.step(out)
            runs[escape] = (status, poses)
        status, poses = runs[None]
        if status is SkillStatus.SUCCESS and len({p[:2] for p in poses}) == len(poses):
            assert runs[1] == runs[None]
            compared += 1
    assert compared >= 3


def test_roamed_starts_put_the_agent_anywhere_it_can_walk_to():
    """With skills.pretrain.roam, a start opens closed doors at random and moves the agent to
    an empty cell it can walk to; the start still has a target the skill can reach."""
    from llmhrl.runner.pretrain import sub_env

    sub = sub_env(make_cfg("skills=learned", "skills.pretrain.roam=1.0"), "goto")
    for i in range(10):
        sub.reset(seed=i)
        assert sub.env.grid.get(*sub.env.agent_pos) is None  # not on a door or an object
        assert sub.skill.applies and sub.skill._plan
    base = _env("key_corridor_v1", 3)
    closed = [c for c in base.grid.grid if c is not None and c.type == "door" and not c.is_open and not c.is_locked]
    locked = [c for c in base.grid.grid if c is not None and c.type == "door" and c.is_locked]
    assert closed and locked
    cells, opened = set(), 0
    for _ in range(20):
        env = copy.deepcopy(base)
        sub._roam(env)
        assert env.grid.get(*env.agent_pos) is None
        doors = [c for c in env.grid.grid if c is not None and c.type == "door"]
        opened += sum(d.is_open for d in doors) - sum(d.is_open for d in base.grid.grid if d is not None and d.type == "door")
        assert sum(d.is_locked for d in doors) == len(locked)  # locked doors stay locked
        cells.add(tuple(int(v) for v in env.agent_pos))
    assert 0.25 * 20 * len(closed) <= opened <= 0.75 * 20 * len(closed)  # about half of them
    assert len(cells) >= 8  # anywhere, not next to where it stood


def test_finetune_stage_switches_the_starts_and_keeps_the_main_trunk_for_init_from(tmp_path):
    from llmhrl.runner.pretrain import _warm_start

    cfg = make_cfg(*PRETRAIN_TINY, "skills.pretrain.env_steps=1024", "skills.pretrain.finetune.types=[goto]",
                   "skills.pretrain.finetune.env_steps=512", "skills.pretrain.finetune.roam=1.0")
    meta = pretrain(cfg, "goto", tmp_path / "goto", progress=False)
    assert meta["train_env_steps"] == 1536 and meta["config"]["finetune"]["roam"] == 1.0
    main = torch.load(tmp_path / "goto" / "checkpoint_main.pt", weights_only=False)
    final = torch.load(tmp_path / "goto" / "checkpoint.pt", weights_only=False)
    assert main["hl_steps"] == 1024 and final["hl_steps"] == 1536  # pretraining stores its env steps there
    assert all(e.roam == 0.0 for e in pickle.loads(main["collector"]).envs)
    assert all(e.roam == 1.0 for e in pickle.loads(final["collector"]).envs)
    # a type that starts from goto's trunk gets it as of goto's main stage, before fine-tuning
    learner = _learner(cfg, 4)
    _warm_start(learner, tmp_path / "goto")
    got = learner.common.state_dict()
    assert all(torch.equal(got[k], v) for k, v in main["learner"]["common"].items())
    assert not all(torch.equal(got[k], v) for k, v in final["learner"]["common"].items())
    assert pretrain(cfg, "pick", tmp_path / "pick", progress=False)["train_env_steps"] == 1024  # not listed


def test_a_finished_pretraining_resumed_into_the_finetune_stage_matches_a_straight_run(tmp_path):
    """How the shipped goto and pick weights were made: a finished main stage, continued from
    its checkpoint into the fine-tuning stage, gives the metrics of one run through both."""
    stage = ["skills.pretrain.finetune.env_steps=512", "skills.pretrain.finetune.roam=1.0"]
    straight = make_cfg(*PRETRAIN_TINY, "skills.pretrain.env_steps=1024", "skills.pretrain.finetune.types=[goto]",
                        *stage)
    pretrain(straight, "goto", tmp_path / "a", progress=False)
    main_only = make_cfg(*PRETRAIN_TINY, "skills.pretrain.env_steps=1024", *stage)
    pretrain(main_only, "goto", tmp_path / "b", progress=False)
    (tmp_path / "b" / "goto.json").unlink()
    pretrain(straight, "goto", tmp_path / "b", progress=False)
    keys = ("env_steps", "episodes", "train_success", "loss_objective", "loss_critic", "entropy")
    rows = [[{k: r[k] for k in keys} for r in map(json.loads, (tmp_path / d / "metrics.jsonl").open())]
            for d in ("a", "b")]
    assert len(rows[0]) == 6 and rows[0] == rows[1]
    assert (tmp_path / "b" / "checkpoint_main.pt").exists()


def test_crafter_subtask_env_searches_the_target_once_per_step_with_fresh_answers():
    """The pretraining env shares one nearest-target search per step between the compass and
    the shaping potential: both equal a fresh search of the world at every step and start."""
    from llmhrl.envs import make_task
    from llmhrl.skills.crafter import crafter_skills
    from llmhrl.skills.learned_crafter import CRAFTER_SKILL_TYPES, CrafterSubtaskEnv, crafter_obs

    stype = CRAFTER_SKILL_TYPES["collect_stone"]
    sub = CrafterSubtaskEnv(stype, make_task, crafter_skills(), zombies=0.5, shaping=0.02)
    calls = {"n": 0}
    real = type(stype).nearest

    def counted(self, env):
        calls["n"] += 1
        return real(self, env)

    rng = np.random.default_rng(0)
    checked = 0
    for ep in range(3):
        obs, _ = sub.reset(seed=ep)
        assert np.array_equal(obs["target"], crafter_obs(sub.env, stype)["target"])
        d = stype.distance(sub.env)
        assert sub._phi == (0.0 if d is None else -0.02 * d)
        for _ in range(40):
            type(stype).nearest = counted
            try:
                obs, r, term, trunc, _ = sub.step(int(rng.integers(sub.n_actions)))
            finally:
                type(stype).nearest = real
            assert calls["n"] == 1, calls
            calls["n"] = 0
            assert np.array_equal(obs["target"], crafter_obs(sub.env, stype)["target"])
            if not (term or trunc):
                d = stype.distance(sub.env)
                assert sub._phi == (0.0 if d is None else -0.02 * d)
            checked += 1
            if term or trunc:
                break
    assert checked >= 40


def test_parallel_pretraining_gives_the_weights_of_one_job(tmp_path):
    """``skills.pretrain.jobs=2`` trains the types that start from goto's trunk side by side, after
    goto, and each comes out bit for bit as in a single sequential job."""
    from llmhrl.runner.pretrain import pretrain_all

    common = [o for o in PRETRAIN_TINY if not o.startswith("skills.pretrain.init_from")]
    common += ["skills.pretrain.types=[goto,pick,open_door]", "skills.pretrain.init_from=goto",
               "train.torch_threads=1"]
    metas = {}
    for jobs in (1, 2):
        cfg = make_cfg(*common, f"skills.pretrain.jobs={jobs}", f"skills.pretrain.out={tmp_path / str(jobs)}")
        metas[jobs] = pretrain_all(cfg, progress=False)
    assert list(metas[2]) == ["goto", "pick", "open_door"]
    for t in metas[1]:
        a, b = (np.load(tmp_path / str(j) / t / f"{t}.npz") for j in (1, 2))
        assert sorted(a.files) == sorted(b.files)
        assert all(np.array_equal(a[k], b[k]) for k in a.files), t
        assert metas[1][t]["learned_success"] == metas[2][t]["learned_success"]
    # pick started from goto's trunk, not from scratch: its first-iteration weights differ from a cold start
    cold = make_cfg(*PRETRAIN_TINY, "train.torch_threads=1", f"skills.pretrain.out={tmp_path / 'cold'}")
    pretrain(cold, "pick", tmp_path / "cold" / "pick", progress=False)
    assert not np.array_equal(np.load(tmp_path / "1" / "pick" / "pick.npz")["trunk.w"],
                              np.load(tmp_path / "cold" / "pick" / "pick.npz")["trunk.w"])


def test_pretraining_jobs_must_be_positive():
    from llmhrl.runner.pretrain import pretrain_all

    with pytest.raises(build.ConfigError, match="skills.pretrain.jobs"):
        pretrain_all(make_cfg(*PRETRAIN_TINY, "skills.pretrain.jobs=0"))
    # the pretraining's learner and budgets, as the run's are checked (a traceback from torch or
    # a pretraining of nothing before)
    from llmhrl.runner.pretrain import check

    for override, says in (("skills.pretrain.learner.lr=-1", r"skills.pretrain.learner.lr must be a number > 0"),
                           ("skills.pretrain.learner.num_envs=0", "skills.pretrain.learner.num_envs must be a whole"),
                           ("skills.pretrain.env_steps=0", "skills.pretrain.env_steps must be a whole number >= 1"),
                           ("skills.pretrain.steps.open_box=abc", "skills.pretrain.steps.open_box must be a whole")):
        with pytest.raises(build.ConfigError, match=says):
            check(make_cfg("skills=learned", override))
    check(make_cfg("skills=learned", "env=crafter", "skills.pretrain.env_steps=0"))  # Crafter's own replaces it
    with pytest.raises(build.ConfigError, match="skills.pretrain.crafter.eval_episodes"):
        check(make_cfg("skills=learned", "env=crafter", "skills.pretrain.crafter.eval_episodes=0"))


def test_a_failed_type_stops_the_parallel_pretraining_at_once(tmp_path):
    """pick starts from a trunk that was never trained: its ConfigError reaches the caller while
    goto, with a budget far beyond this test, is still running; goto is stopped, not waited for."""
    from llmhrl.runner.pretrain import pretrain_all

    common = [o for o in PRETRAIN_TINY if not o.startswith("skills.pretrain.init_from")]
    cfg = make_cfg(*common, "skills.pretrain.types=[goto,pick]", "skills.pretrain.init_from={pick: unlock}",
                   "+skills.pretrain.steps.goto=100000000", "skills.pretrain.jobs=2", "train.torch_threads=1",
                   f"skills.pretrain.out={tmp_path}")
    with pytest.raises(build.ConfigError, match="no checkpoint"):
        pretrain_all(cfg, progress=False)
    assert not (tmp_path / "goto" / "goto.json").exists()  # stopped part way


def test_an_init_from_cycle_is_refused_before_training(tmp_path):
    from llmhrl.runner.pretrain import check

    cfg = make_cfg(*PRETRAIN_TINY, "skills.pretrain.types=[goto,pick]",
                   "skills.pretrain.init_from={goto: pick, pick: goto}", f"skills.pretrain.out={tmp_path}")
    with pytest.raises(build.ConfigError, match="cycle"):
        check(cfg)


def test_a_pretraining_resumes_or_skips_only_under_its_own_settings(tmp_path):
    """A finished type is skipped, and a checkpoint resumed, only for the pretraining that wrote
    them (its settings.json): another seed or reward would report one's weights as the other's,
    or mix the two. An unfinished type may continue to a larger budget; train.force retrains."""
    tiny = [*PRETRAIN_TINY, "skills.pretrain.env_steps=256"]
    out = tmp_path / "goto"
    first = pretrain(make_cfg(*tiny), "goto", out, progress=False)
    assert json.loads((out / "settings.json").read_text())["env_steps"] == 256
    assert pretrain(make_cfg(*tiny), "goto", out, progress=False) == first  # the same: skipped
    for change, named in (("seed=1", "seed: 0 -> 1"), ("skills.pretrain.shaping=0.2", "shaping: 0.05 -> 0.2"),
                          ("skills.pretrain.env_steps=512", "env_steps: 256 -> 512")):
        with pytest.raises(CheckpointMismatch, match=re.escape(named)) as e:
            pretrain(make_cfg(*tiny, change), "goto", out, progress=False)
        assert "train.force=true" in str(e.value)
    assert "Delete" in str(e.value) and "goto.json" in str(e.value)  # a larger budget: how to continue
    assert json.loads((out / "goto.json").read_text()) == first  # nothing was retrained
    # unfinished (its checkpoint only): another reward is refused, a larger budget continues
    (out / "goto.json").unlink()
    with pytest.raises(CheckpointMismatch, match="the checkpoint of a pretraining"):
        pretrain(make_cfg(*tiny, "skills.pretrain.shaping=0.2"), "goto", out, progress=False)
    assert pretrain(make_cfg(*tiny, "skills.pretrain.env_steps=512"), "goto", out,
                    progress=False)["train_env_steps"] == 512
    forced = pretrain(make_cfg(*tiny, "seed=1", "train.force=true"), "goto", out, progress=False)
    assert forced["seed"] == 1 and json.loads((out / "settings.json").read_text())["seed"] == 1


def test_every_type_is_checked_before_any_trains(tmp_path):
    from llmhrl.runner.pretrain import pretrain_all

    tiny = [*PRETRAIN_TINY, "skills.pretrain.env_steps=256", f"skills.pretrain.out={tmp_path}"]
    pretrain(make_cfg(*tiny), "pick", tmp_path / "pick", progress=False)
    with pytest.raises(CheckpointMismatch, match="skills pretrain pick"):
        pretrain_all(make_cfg(*tiny, "seed=2", "skills.pretrain.types=[goto,pick]"), progress=False)
    assert not (tmp_path / "goto").exists()  # listed first, but not started
