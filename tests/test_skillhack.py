"""SkillHack on MiniHack: levels, the paper's skills from prepared states, text, oracle."""

import pickle

import numpy as np
import pytest

from llmhrl.envs import make_task
from llmhrl.envs.skillhack.levels import LevelGenerator  # minihack without its slow detour

from llmhrl.envs.skillhack.tasks import CLASS_ID, S_LAVA, BattleEnv, FrozenLavaCrossEnv, SkillHackTaskEnv
from llmhrl.skills.base import SkillStatus
from llmhrl.skills.option_env import OptionEnv
from llmhrl.skills.skillhack import skillhack_skills

TASKS = ("battle", "frozen_lava_cross")


def option_env(task: str, seed: int = 0) -> OptionEnv:
    env = OptionEnv(make_task(task), skillhack_skills(40), max_decisions=12)
    env.reset(seed=seed)
    return env


def run(env: OptionEnv, skill: str) -> dict:
    return env.step(env.library.index[skill])[4]


@pytest.mark.parametrize("task", TASKS)
def test_level_is_deterministic_under_a_seed(task):
    a, b, c = option_env(task, 3), option_env(task, 3), option_env(task, 4)
    assert np.array_equal(a.unwrapped.obs["chars"], b.unwrapped.obs["chars"])
    assert not np.array_equal(a.unwrapped.obs["chars"], c.unwrapped.obs["chars"])
    for _ in range(3):  # and so are the game's answers to the same skills
        ia, ib = run(a, "PickUp"), run(b, "PickUp")
        assert ia == ib
    assert np.array_equal(a.unwrapped.obs["glyphs"], b.unwrapped.obs["glyphs"])


def test_frozen_lava_cross_spawns_a_wand_or_a_horn():
    seen = set()
    for seed in range(12):
        env = option_env("frozen_lava_cross", seed)
        cls = env.unwrapped.classes()
        assert (cls == CLASS_ID["lava"]).sum() == 5  # the river
        seen |= {"wand"} if (cls == CLASS_ID["wand"]).any() else set()
        seen |= {"horn"} if (cls == CLASS_ID["tool"]).any() else set()
    assert seen == {"wand", "horn"}


def test_the_papers_skills_with_their_descriptions():
    lib = skillhack_skills()
    assert lib.descriptions == ["ApplyFrostHorn", "Eat", "Fight", "NavigateLava", "PickUp", "PutOn",
                                "TakeOff", "Unlock", "Wear", "Wield", "ZapWandOfCold"]


def test_battle_skills_pick_wield_fight():
    env = option_env("battle", 0)
    task = env.unwrapped
    assert run(env, "Wield")["status"] == "failure"  # no sword yet: fails at once
    assert env.env_steps == 1
    while not task.find_items("sword"):
        assert run(env, "PickUp")["status"] == "success"
    assert "picked up a silver saber" in env.l_traj  # the game's words
    assert task.oracle_subtask() == "Wield"
    info = run(env, "Wield")
    assert info["status"] == "success" and task.find_items("sword")[0]["in_use"]
    assert env.l_traj.endswith("wield a silver saber")
    assert task.subtasks_done() == 2 and task.oracle_subtask() == "Fight"
    info = run(env, "Fight")
    assert info["success"] and info["status"] == "interrupted"  # the kill ends the episode


def test_battle_kill_with_the_club_is_a_failure():
    env = option_env("battle", 1)
    info = run(env, "Fight")
    while info["status"] != "interrupted" and env.decisions < 12:
        info = run(env, "Fight")
    assert env.unwrapped.killed and not info["success"]


def test_lava_skills_freeze_and_cross():
    for seed in range(4):
        env = option_env("frozen_lava_cross", seed)
        task = env.unwrapped
        assert run(env, "NavigateLava")["status"] == "failure"  # no path past the lava
        assert run(env, "ZapWandOfCold")["status"] == "failure"  # nothing to zap
        assert run(env, "PickUp")["status"] == "success"
        assert run(env, "PickUp")["status"] == "failure"  # nothing left on the floor
        skill = task.oracle_subtask()
        assert skill in ("ZapWandOfCold", "ApplyFrostHorn")
        other = "ApplyFrostHorn" if skill == "ZapWandOfCold" else "ZapWandOfCold"
        assert run(env, other)["status"] == "failure"  # the other item is not carried
        lava = (task.cmap() == S_LAVA).sum()
        assert run(env, skill)["status"] == "success"
        assert (task.cmap() == S_LAVA).sum() < lava and task.frozen()
        assert "the lava cools and solidifies" in env.l_traj
        info = run(env, "NavigateLava")
        assert info["success"]


def test_item_skills_report_failure_without_their_item():
    env = option_env("battle", 2)
    for skill in ("PutOn", "Wear", "Unlock", "ApplyFrostHorn", "Eat"):
        assert run(env, skill)["status"] == "failure", skill
    assert run(env, "TakeOff")["status"] == "success"  # the Caveman's leather armor
    assert run(env, "TakeOff")["status"] == "failure"  # nothing left to take off


def test_eat_an_apple():
    env = option_env("battle", 0)
    task = env.unwrapped
    for _ in range(2):
        run(env, "PickUp")
    assert task.find_items("apple")
    assert run(env, "Eat")["status"] == "success"
    assert not task.find_items("apple") and "ate an apple" in env.l_traj


@pytest.mark.parametrize("task", TASKS)
def test_oracle_solves_the_task(task):
    wins = 0
    for seed in range(10):
        env = option_env(task, 100 + seed)
        done = False
        while not done:
            _, _, term, trunc, info = env.step(env.library.index[env.unwrapped.oracle_subtask()])
            done = term or trunc
        wins += info["success"]
    assert wins >= 9


def test_env_pickles_mid_episode_by_replaying_its_keys():
    env = option_env("frozen_lava_cross", 5)
    run(env, "PickUp")
    twin = pickle.loads(pickle.dumps(env))
    assert np.array_equal(twin.unwrapped.obs["glyphs"], env.unwrapped.obs["glyphs"])
    assert [run(twin, s) for s in ("ZapWandOfCold", "ApplyFrostHorn", "NavigateLava")] == \
           [run(env, s) for s in ("ZapWandOfCold", "ApplyFrostHorn", "NavigateLava")]


def test_caption_and_prompt_speak_nethack(tiny_cfg):
    from llmhrl.runner import build, parts

    cfg = tiny_cfg("env=skillhack", "task=battle", "prior=simulated")
    env = build.option_env(cfg)
    env.reset(seed=0)
    assert "silver saber" in env.state_text and "newt" in env.state_text
    prompts = parts._prompts(cfg)
    text = prompts.render(env.goal, "picked up a silver saber", "Wield", env.library.descriptions,
                          env.state_text)
    assert "You are a NetHack Agent equipped with the following skills" in text
    assert "Goal: Battle the Monster\nSo far: picked up a silver saber\nObservation: I see" in text
    assert text.endswith("Question: Should I Wield?\nAnswer:")
    assert BattleEnv.goal_texts() == ["Battle the Monster"]
    assert FrozenLavaCrossEnv.goal_texts() == ["Reach the staircase past the lava"]


def test_bench_skillhack_reports_a_ratio():
    from llmhrl.runner.bench import bench

    out = bench("frozen_lava_cross", steps=300)
    assert out["bare_minihack_steps_per_s"] > 0 and out["option_env_steps_per_s"] > 0
    assert out["option_decisions_per_s"] <= out["option_env_steps_per_s"]  # a skill is >= 1 step


class Wardrobe(SkillHackTaskEnv):
    """A prepared state for the item skills the two tasks do not need: a robe, an amulet, a
    towel and a key on the floor, and a locked door."""

    goal = "Battle the Monster"

    def des_file(self):
        gen = LevelGenerator(map="-------\n|.....|\n|.....+\n|.....|\n-------", lit=True)
        for symbol, name, x in (("[", "robe", 1), ('"', "amulet of life saving", 2), ("(", "towel", 3),
                                ("(", "skeleton key", 4)):
            gen.add_line(f"OBJECT:('{symbol}',\"{name}\"),({x},1)")
        gen.add_line("DOOR:locked,(6,2)")
        gen.add_line("BRANCH:(1,3,1,3),(0,0,0,0)")
        return gen.get_des()

    def _succeeded(self, reward):
        return False

    def subtasks_done(self):
        return 0

    def oracle_subtask(self):
        return "PickUp"


def test_wear_put_on_take_off_unlock_from_a_prepared_state():
    env = OptionEnv(Wardrobe(), skillhack_skills(60), max_decisions=30)
    env.reset(seed=0)
    assert run(env, "Unlock")["status"] == "failure"  # no key yet
    for _ in range(4):
        assert run(env, "PickUp")["status"] == "success"
    assert run(env, "Wear")["status"] == "success" and "wear a robe" in env.l_traj
    assert run(env, "PutOn")["status"] == "success" and "put on an oval amulet" in env.l_traj
    assert [it["in_use"] for it in env.unwrapped.find_items("amulet")] == [True]
    assert run(env, "TakeOff")["status"] == "success" and "took off a +1 robe" in env.l_traj
    assert not env.unwrapped.find_items("robe")[0]["in_use"]
    assert run(env, "Unlock")["status"] == "success"
    assert "you succeed in unlocking the door" in env.l_traj


def test_creating_levels_logs_no_nle_info(caplog):
    """nle logs "Not saving any NLE data." at INFO per env: a FAST=1 sweep's log had 71 of them."""
    import logging

    with caplog.at_level(logging.INFO):
        env = make_task("battle")
        env.reset(seed=0)
        env.reset(seed=1)
    assert not [r for r in caplog.records if r.name.startswith("nle")]


def test_minihack_is_imported_with_its_text_preprocessor_as_without_the_shortcut():
    """llmhrl imports minihack hiding `inflect` from that one import (where stanza is missing):
    minihack ends with the same setting it reaches on its own, and `inflect` imports afterwards."""
    import subprocess
    import sys

    show = "import minihack.wiki as w; print(w.PREPROCESSING_ALLOWED, type(w.import_error).__name__)"
    ours = subprocess.run([sys.executable, "-c", f"import llmhrl.envs.skillhack.levels; {show}; import inflect"],
                          capture_output=True, text=True, timeout=120)
    ref = subprocess.run([sys.executable, "-c", show], capture_output=True, text=True, timeout=120)
    assert ours.returncode == 0 and ref.returncode == 0, ours.stderr[-2000:] + ref.stderr[-2000:]
    assert ours.stdout == ref.stdout and ref.stdout.strip()
