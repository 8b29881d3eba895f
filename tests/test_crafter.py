"""Crafter: the adapter (determinism, crafter's own dynamics), the world generator, the
captioner, each skill where it can and cannot succeed, the oracle, a short training run."""

import json
import types

import crafter
import numpy as np
import pytest
from crafter import objects

from llmhrl.envs.crafter.caption import caption
from llmhrl.envs.crafter.game import Game
from llmhrl.runner import build
from llmhrl.runner.train import train


def _env(tiny_cfg, task="make_stone_pickaxe", *extra):
    cfg = tiny_cfg("env=crafter", f"task={task}", *extra)
    return build.option_env(cfg)


def _known_state(tiny_cfg, seed, radius=6):
    """An env reset to ``seed`` with grass around the player and no creature near it, to build
    a known state on: (option env, task, world, player, player's x, y)."""
    env = _env(tiny_cfg)
    env.reset(seed=seed)
    task = env.unwrapped
    world, player = task.world, task.player
    x, y = (int(v) for v in player.pos)
    for obj in world.objects:
        if obj is not player and abs(obj.pos[0] - x) <= radius and abs(obj.pos[1] - y) <= radius:
            world.remove(obj)
    world._mat_map[x - radius:x + radius + 1, y - radius:y + radius + 1] = world._mat_ids["grass"]
    return env, task, world, player, x, y


def test_same_seed_same_episode(tiny_cfg):
    runs = []
    for _ in range(2):
        env = _env(tiny_cfg)
        obs, _ = env.reset(seed=7)
        trace = [obs["map"].copy()]
        rng = np.random.RandomState(0)
        for _ in range(15):
            obs, r, term, trunc, info = env.step(int(rng.randint(env.n_actions)))
            trace.append(obs["map"].copy())
            trace.append(obs["inventory"].copy())
            if term or trunc:
                break
        runs.append((trace, env.env_steps, env.unwrapped.caption()))
    assert all(np.array_equal(a, b) for a, b in zip(runs[0][0], runs[1][0]))
    assert runs[0][1:] == runs[1][1:]
    other = _env(tiny_cfg)
    other.reset(seed=8)
    assert not np.array_equal(other.unwrapped.world._mat_map, env.unwrapped.world._mat_map)


def test_game_steps_like_crafter():
    """Without the easier knobs and with crafter's own generator, the pixel-free Game follows
    crafter.Env exactly: the object updates found through the object map are crafter's."""
    game = Game(life_rate=1.0, zombie_rate=1.0, skeleton_rate=1.0, fast_worldgen=False, length=10000)
    stock = crafter.Env(seed=3)
    # crafter picks the creature to despawn from a set (memory order); give the stock env the
    # same world order, so both draw the same creature
    stock._balance_chunk = types.MethodType(Game._balance_chunk, stock)
    stock._obs = lambda: None  # crafter's night rendering draws from the world's random state
    game.reset(seed=3)
    stock.reset()
    assert np.array_equal(game.world._mat_map, stock._world._mat_map)
    rng = np.random.RandomState(1)
    for t in range(400):
        a = int(rng.randint(len(crafter.constants.actions)))
        game.step(a)
        stock.step(a)
        assert tuple(game.player.pos) == tuple(stock._player.pos), t
        assert game.player.inventory == stock._player.inventory, t
        ours = sorted((type(o).__name__, tuple(o.pos)) for o in game.world.objects if o is not game.player)
        theirs = sorted((type(o).__name__, tuple(o.pos)) for o in stock._world.objects
                        if o is not stock._player)
        assert ours == theirs, t
    # looking at the game does not change it
    state = game.world.random.get_state()[2]
    assert game.image().shape == (64, 64, 3) and game.world.random.get_state()[2] == state


def test_numpy_worldgen_matches_crafter_statistics():
    fast, slow = Game(fast_worldgen=True), Game(fast_worldgen=False)
    counts = {True: [], False: []}
    for seed in range(6):
        for flag, g in ((True, fast), (False, slow)):
            g.reset(seed=seed)
            counts[flag].append([g.world.count(m) for m in ("tree", "stone", "water", "sand", "path")])
    a, b = np.mean(counts[True], 0), np.mean(counts[False], 0)
    assert np.all(np.abs(a - b) <= 0.05 * b + 3), (a, b)
    # the same seed gives the same world, every time
    fast.reset(seed=11)
    first = fast.world._mat_map.copy()
    fast.reset(seed=12)
    fast.reset(seed=11)
    assert np.array_equal(first, fast.world._mat_map)


def test_caption_of_a_known_state(tiny_cfg):
    env, task, world, player, x, y = _known_state(tiny_cfg, seed=0)
    world[(x + 1, y)] = "tree"
    world[(x - 2, y)] = "water"
    world[(x, y + 2)] = "table"
    cow = objects.Cow(world, (x + 2, y + 2))
    world.add(cow)
    inv = player.inventory
    inv.update(wood=3, wood_pickaxe=1, drink=2)
    assert caption(world, player) == ("Near you: cow, table, tree, water. You have: 3 wood, "
                                      "1 wood pickaxe. You feel: thirsty.")
    inv.update(wood=0, wood_pickaxe=0, drink=9)
    world.remove(cow)
    assert task.caption() == "Near you: table, tree, water. You have nothing."
    assert env.state_text == task.caption()


def _run_skill(env, name):
    """(status, duration) of one skill; a skill that completes the task itself ends the
    episode ("interrupted" with success), which counts as its success here."""
    _, _, term, trunc, info = env.step(env.library.index[name])
    status = "success" if info["status"] == "interrupted" and info["success"] else info["status"]
    return status, info["duration"]


PRECONDITION = {  # skill -> inventory that makes it possible (tables are placed by the test)
    "collect wood": {},
    "collect stone": {"wood_pickaxe": 1},
    "collect coal": {"wood_pickaxe": 1},
    "drink water": {},
    "eat cow": {},
    "place table": {"wood": 2},
    "place stone": {"stone": 1},
    "place plant": {"sapling": 1},
    "make wood pickaxe": {"wood": 1},
    "make stone pickaxe": {"wood": 1, "stone": 1},
    "make wood sword": {"wood": 1},
}
NEEDS_TABLE = {"make wood pickaxe", "make stone pickaxe", "make wood sword"}


@pytest.mark.parametrize("skill", sorted(PRECONDITION))
def test_skill_succeeds_where_possible_and_fails_where_not(tiny_cfg, skill):
    env = _env(tiny_cfg, "make_stone_pickaxe", "env.game.zombie_rate=0")
    ok, failed_fast = 0, 0
    seeds = range(8)
    for seed in seeds:
        env.reset(seed=seed)
        task = env.unwrapped
        if skill in NEEDS_TABLE:
            x, y = (int(v) for v in task.player.pos)
            task.world[(x + 1, y + 1)] = "table"
        task.player.inventory.update(PRECONDITION[skill])
        status, _ = _run_skill(env, skill)
        ok += status == "success"
    for seed in seeds:  # without the inventory (or the table), the skill fails at once
        if not PRECONDITION[skill] and skill not in NEEDS_TABLE:
            break
        env.reset(seed=seed)
        env.unwrapped.player.inventory.update({k: 0 for k in PRECONDITION[skill]})
        status, k = _run_skill(env, skill)
        failed_fast += status == "failure" and k == 1
    assert ok >= 7, f"{skill}: {ok}/8 successes where possible"
    if PRECONDITION[skill] or skill in NEEDS_TABLE:
        assert failed_fast == 8, f"{skill}: {failed_fast}/8 immediate failures where impossible"


def test_make_needs_a_table_in_reach(tiny_cfg):
    env = _env(tiny_cfg)
    env.reset(seed=1)
    env.unwrapped.player.inventory.update(wood=1)
    assert env.unwrapped.count("table") == 0
    assert _run_skill(env, "make wood pickaxe") == ("failure", 1)


@pytest.mark.parametrize("task", ["make_wood_pickaxe", "get_stone", "make_stone_pickaxe"])
def test_oracle_solves_the_task(tiny_cfg, task):
    env = _env(tiny_cfg, task)
    wins = 0
    for seed in range(10):
        env.reset(seed=100 + seed)
        for _ in range(env.max_decisions):
            _, r, term, trunc, info = env.step(env.library.index[env.unwrapped.oracle_subtask()])
            if term or trunc:
                break
        wins += info["success"]
        if info["success"]:
            assert r > 0
    assert wins >= 9, f"oracle {wins}/10 on {task}"


def test_shaping_counts_the_plan(tiny_cfg):
    env = _env(tiny_cfg)
    env.reset(seed=2)
    task = env.unwrapped
    assert task.subtasks_done() == 0
    _run_skill(env, "collect wood")
    assert task.subtasks_done() == 1


def test_short_llmxhrl_run_end_to_end(tiny_cfg, tmp_path):
    cfg = tiny_cfg("env=crafter", "task=make_wood_pickaxe", "train.env_steps=800")
    result = train(cfg, tmp_path)
    rows = [json.loads(line) for line in (tmp_path / "metrics.jsonl").read_text().splitlines()]
    assert rows[-1]["env_steps"] >= 800 and rows[-1]["prior_queries"] > 0
    assert result["train_prior"].startswith("minilm") and result["prior_queries"] == 0
    assert 0.0 <= result["success_rate"] <= 1.0 and result["episodes"] == 3


def test_achievement_score_formula():
    from crafter import constants

    from llmhrl.envs.crafter.tasks import achievement_score

    assert achievement_score([[]]) == 0.0
    assert abs(achievement_score([list(constants.achievements)]) - 100.0) < 1e-9
    # one achievement in half of the episodes: exp(ln(51) / 22) - 1
    expected = float(np.exp(np.log(51.0) / len(constants.achievements)) - 1)
    assert abs(achievement_score([["collect_wood"], []]) - expected) < 1e-9


def test_place_stone_never_walks_into_lava(tiny_cfg):
    env, task, world, player, x, y = _known_state(tiny_cfg, seed=4)
    fx, fy = player.facing
    for cell in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
        world[cell] = "lava"  # lava takes stone, but a move towards it walks in: death
    world[(x + fx, y + fy)] = "tree"  # the faced cell takes no stone
    world[(x - fx, y - fy)] = "water"  # behind: takes stone, and a move towards it only turns
    task.player.inventory.update(stone=1)
    status, _ = _run_skill(env, "place stone")
    assert status == "success" and task.player.health > 0
    assert tuple(int(v) for v in player.pos) == (x, y)
    assert world[(x - fx, y - fy)][0] == "stone"
