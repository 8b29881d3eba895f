"""The uArm block tasks: simulator, skills, Q-learning, and the G-code driver on a real pty."""

import itertools
import json
import os
import threading

import numpy as np
import pytest

from llmhrl.envs import make_task
from llmhrl.envs.uarm.blocks import GREEN, GRIP, HELD, MOVE_A, NOTHING, RED, RELEASE, WAIT
from llmhrl.learners.qlearning import QConfig, TabularQ
from llmhrl.skills.option_env import OptionEnv
from llmhrl.skills.uarm import uarm_skills
from tests.conftest import crash_on


def valid_states():
    """Every state the paper's four values can take with two blocks: a block is in a zone or
    held, the arm holds at most one, and two blocks share a zone only on the tray."""
    for arm, red, green in itertools.product(range(3), range(4), range(4)):
        if red == HELD and green == HELD:
            continue
        holding = RED if red == HELD else GREEN if green == HELD else NOTHING
        yield arm, holding, red, green


def expected(env, state, action):
    """The transition written out case by case."""
    arm, holding, red, green = state
    loc = {RED: red, GREEN: green}
    tray = env.has_tray
    if action in (0, 1, 2):
        return action, holding, red, green
    here = [c for c in (RED, GREEN) if loc[c] == arm]
    if action == GRIP:
        if holding != NOTHING or not here:
            return state
        block = here[0] if len(here) == 1 else env._top
        loc[block] = HELD
        return arm, block, loc[RED], loc[GREEN]
    if action == RELEASE:
        if holding == NOTHING or (here and not (tray and arm == env.tray_zone)):
            return state
        loc[holding] = arm
        return arm, NOTHING, loc[RED], loc[GREEN]
    return state  # WAIT


@pytest.mark.parametrize("task", ["desk_cleanup", "swap_blocks"])
def test_every_primitive_from_every_state(task):
    env = make_task(task).unwrapped
    env.reset(seed=0)
    n = 0
    for state in valid_states():
        if state[2] == state[3] and not (env.has_tray and state[2] == env.tray_zone):
            continue  # two blocks in one zone exist only on the tray
        for action in (0, 1, 2, GRIP, RELEASE, WAIT):
            env.set_state(state)
            want = expected(env, state, action)
            env.transition(action)
            assert env.state == want, (state, action)
            n += 1
    assert n > 150


@pytest.mark.parametrize("task", ["desk_cleanup", "swap_blocks"])
def test_every_skill_from_every_state(task):
    """Each skill from each reachable state: success exactly when its effect shows."""
    env = OptionEnv(make_task(task), uarm_skills(), max_decisions=20)
    env.reset(seed=0)
    world = env.unwrapped
    for state in valid_states():
        if state[2] == state[3] and not (world.has_tray and state[2] == world.tray_zone):
            continue
        for i, skill in enumerate(env.library.skills):
            world.set_state(state)
            if world.success:
                continue
            env.decisions = world.steps = 0
            info = env.step(i)[4]
            # a skill that completes the task ends the episode: "interrupted", with success
            desc = skill.description
            ok = info["status"] == "success" or (info["status"] == "interrupted" and info["success"])
            if desc.startswith("pick"):
                block = RED if "red" in desc else GREEN
                assert ok == (world.holding == block), (state, desc)
            elif desc.startswith("place"):
                zone = "abc".index(desc[-1])
                assert ok == (state[1] != NOTHING and world.holding == NOTHING
                              and world.loc[state[1]] == zone), (state, desc)
            else:
                assert ok and world.arm == "abc".index(desc[-1])
            if info["status"] == "failure":
                assert world.state == tuple(state) or desc.startswith("pick")


def test_random_placements_from_the_seed_and_the_oracle():
    a, b = make_task("swap_blocks", layout_seed=3).unwrapped, make_task("swap_blocks", layout_seed=4).unwrapped
    layouts = set()
    for s in range(6):
        a.reset(seed=s)
        layouts.add((a.loc[RED], a.loc[GREEN]))
    assert len(layouts) == 1  # fixed per run ...
    b.reset(seed=0)
    free = make_task("swap_blocks", layout_seed=None).unwrapped
    assert len({(free.reset(seed=s), free.loc[RED], free.loc[GREEN])[1:] for s in range(20)}) == 6  # ... or not
    for task in ("desk_cleanup", "swap_blocks"):
        env = OptionEnv(make_task(task, layout_seed=None), uarm_skills(), max_decisions=20)
        for s in range(20):
            env.reset(seed=s)
            done = False
            while not done:
                _, _, t, tr, info = env.step(env.library.index[env.unwrapped.oracle_subtask()])
                done = t or tr
            assert info["success"], (task, s)


def test_caption_says_where_the_blocks_are():
    env = make_task("desk_cleanup").unwrapped
    env.reset(seed=0)
    env.set_state((0, RED, HELD, 1))
    assert env.caption() == ("The arm is over zone A, holding the red block; the red block is held "
                             "by the arm, the green block is in zone B.")


def test_q_update_against_a_hand_computation():
    q = TabularQ(3, QConfig(alpha=0.5, gamma=0.9))
    s, s2 = {"state": np.array([0, 0, 1, 2])}, {"state": np.array([1, 1, 3, 2])}
    q.values(s2)[:] = [0.2, 0.6, -1.0]
    q.values(s)[:] = [0.1, 0.0, 0.0]
    td = q.update(s, 0, reward=0.5, duration=2, next_obs=s2, terminal=False)
    # target = 0.5 + 0.9**2 * 0.6 = 0.986; Q <- 0.1 + 0.5 * (0.986 - 0.1) = 0.543
    assert td == pytest.approx(0.886) and q.values(s)[0] == pytest.approx(0.543)
    q.update(s, 1, reward=1.0, duration=3, next_obs=s2, terminal=True)  # no bootstrap
    assert q.values(s)[1] == pytest.approx(0.5)
    rng = np.random.default_rng(0)
    picks = [q.act(s, np.array([0.0, 0.0, 50.0]), rng) for _ in range(20)]
    assert set(picks) == {2}  # a large prior bias decides, as lambda * p_CS does
    assert q.greedy(s, rng) == 0


def test_qlearning_run_end_to_end_and_resume(tiny_cfg, tmp_path, monkeypatch):
    from llmhrl.learners import qlearning
    from llmhrl.runner.train import train

    cfg = tiny_cfg("env=uarm", "task=swap_blocks", "learner=qlearning", "prior=simulated",
                   "train.episodes=30", "train.checkpoint_every=5", "eval.episodes=5")
    train(cfg, tmp_path / "full")
    rows = [json.loads(x) for x in (tmp_path / "full" / "metrics.jsonl").read_text().splitlines()]
    assert len(rows) == 30 and rows[0]["prior"] == "simulated(error_rate=0.1)"
    undo = crash_on(monkeypatch, qlearning.TabularQ, "update", 90)
    with pytest.raises(KeyboardInterrupt):
        train(cfg, tmp_path / "cut")
    undo()
    train(cfg, tmp_path / "cut")
    assert (tmp_path / "cut" / "metrics.jsonl").read_text() == (tmp_path / "full" / "metrics.jsonl").read_text()
    assert json.loads((tmp_path / "cut" / "eval.json").read_text())["success_rate"] == \
        json.loads((tmp_path / "full" / "eval.json").read_text())["success_rate"]


def test_qlearning_needs_an_episode_budget(tiny_cfg):
    from llmhrl.runner import build

    with pytest.raises(build.ConfigError, match="train.episodes"):
        build.check(tiny_cfg("env=uarm", "task=swap_blocks", "learner=qlearning", "train.episodes=0"))


# -- the driver against a simulated arm on a pseudo-terminal ------------------------------------

class FakeArm(threading.Thread):
    """The firmware's side of the serial line: answers ``#n ...`` with ``$n ok``, reports its
    position, and can fall silent or hang up after ``cut`` commands."""

    def __init__(self, master: int, silent_after: int | None = None, hangup_after: int | None = None):
        super().__init__(daemon=True)
        self.master, self.silent_after, self.hangup_after = master, silent_after, hangup_after
        self.lines: list[str] = []
        self.pos = [150.0, 0.0, 120.0]

    def run(self):
        buf = b""
        while True:
            try:
                data = os.read(self.master, 1024)
            except OSError:
                return
            if not data:
                return
            buf += data
            while b"\n" in buf:
                raw, buf = buf.split(b"\n", 1)
                n, _, gcode = raw.decode().strip().partition(" ")
                self.lines.append(gcode)
                if self.hangup_after is not None and len(self.lines) > self.hangup_after:
                    os.close(self.master)
                    return
                if self.silent_after is not None and len(self.lines) > self.silent_after:
                    continue
                reply = "ok"
                if gcode.startswith("G0"):
                    self.pos = [float(t[1:]) for t in gcode.split()[1:4]]
                elif gcode == "P2220":
                    reply = "ok X{:.2f} Y{:.2f} Z{:.2f}".format(*self.pos)
                os.write(self.master, f"${n[1:]} {reply}\n".encode())


@pytest.fixture
def arm():
    from llmhrl.robot.uarm import ArmConfig, UArmDriver

    made = []

    def _make(**kw):
        master, slave = os.openpty()
        fake = FakeArm(master, **kw)
        fake.start()
        driver = UArmDriver(os.ttyname(slave), ArmConfig(timeout=1.0))
        made.append((driver, slave))
        return driver, fake

    yield _make
    for driver, slave in made:
        driver.close()
        os.close(slave)


def test_driver_sends_the_gcode_of_each_skill(arm):
    from llmhrl.envs.uarm.blocks import DeskCleanUpEnv
    from llmhrl.robot.estimators import StateEstimator
    from llmhrl.robot.run import RealBlockWorld

    driver, fake = arm()
    sim = DeskCleanUpEnv()
    sim.reset(seed=0)
    sim.set_state((1, NOTHING, 0, 1))

    class Mirror(StateEstimator):  # the blocks as the simulator has them after each motion
        def estimate(self):
            return sim.holding, sim.loc[RED], sim.loc[GREEN]

    world = RealBlockWorld(driver, Mirror(), DeskCleanUpEnv())
    lib = uarm_skills()
    fake.lines.clear()
    skill = lib[lib.index["pick red block"]]
    skill.begin(world)
    while isinstance(a := skill.act(world), int):
        sim.transition(a)
        world.step(a)
    assert world.holding == RED
    # over zone A (then the arm's zone from its report), down, suction on, up (and its report)
    assert fake.lines == ["G0 X200.0 Y-100.0 Z80.0 F5000", "P2220",
                          "P2220", "G0 X200.0 Y-100.0 Z25.0 F5000", "M2231 V1",
                          "G0 X200.0 Y-100.0 Z80.0 F5000", "P2220"]
    fake.lines.clear()
    driver.execute(RELEASE)
    assert fake.lines == ["P2220", "G0 X200.0 Y-100.0 Z35.0 F5000", "M2231 V0",
                          "G0 X200.0 Y-100.0 Z80.0 F5000"]
    assert driver.zone() == 0


def test_driver_refuses_targets_outside_the_workspace(arm):
    from llmhrl.robot.uarm import WorkspaceError

    driver, fake = arm()
    driver.cfg.zones = ((400.0, 0.0), (200.0, 0.0), (200.0, 100.0))  # zone A beyond x <= 300
    fake.lines.clear()
    with pytest.raises(WorkspaceError, match="outside the safe workspace.*parked"):
        driver.execute(MOVE_A)
    assert not any(line.startswith("G0 X400") for line in fake.lines)  # never sent
    assert fake.lines[-2:] == ["M2231 V0", "G0 X150.0 Y0.0 Z120.0 F5000"]  # parked


def test_driver_times_out_when_the_arm_stops_answering(arm):
    from llmhrl.robot.uarm import ArmTimeout

    driver, fake = arm(silent_after=1)
    driver.execute(MOVE_A + 1)
    with pytest.raises(ArmTimeout, match="did not answer.*could not be parked"):
        driver.execute(MOVE_A + 2)


def test_driver_reports_a_disconnect_mid_skill(arm):
    from llmhrl.robot.uarm import ArmError

    driver, fake = arm(hangup_after=3)
    driver.execute(MOVE_A)  # one G0
    with pytest.raises(ArmError, match="could not be parked"):
        driver.execute(GRIP)  # P2220, G0 down, then the line goes dead
    assert len(fake.lines) == 4


def test_robot_run_refuses_a_non_uarm_run(tmp_path):
    from tests.conftest import run_cli

    (tmp_path / "config.yaml").write_text("learner: {name: ppo}\nenv: {name: minigrid}\n")
    (tmp_path / "checkpoint.pt").write_bytes(b"")
    r = run_cli("robot", "run", str(tmp_path), "--port", "/dev/null")
    assert r.returncode != 0 and "needs env=uarm learner=qlearning" in (r.stderr + r.stdout)


def test_bar_figure_from_a_synthetic_episode_sweep(tmp_path):
    from llmhrl.analysis.figures import make_figures

    for seed, (a, b) in enumerate([(1.0, 0.0), (1.0, 1.0), (0.0, 0.0), (1.0, 0.0)]):
        for method, success in (("llmxhrl", a), ("vanilla", b)):
            d = tmp_path / "sweep" / f"swap_blocks_{method}_seed{seed}"
            d.mkdir(parents=True)
            (d / "eval.json").write_text(json.dumps({
                "task": "swap_blocks", "method": method, "seed": seed, "success_rate": success,
                "train_episodes": 100, "train_prior": "simulated(error_rate=0.1)" if method == "llmxhrl" else None}))
            (d / "metrics.jsonl").write_text(json.dumps({"episode": 1, "train_success": 0.0}) + "\n")
    paths = make_figures(tmp_path / "sweep", tmp_path / "fig", lambda task, runs: {"top1_accuracy": 0.7})
    assert {p.name for p in paths} == {"uarm.png", "uarm.pdf", "uarm.md"}
    table = (tmp_path / "fig" / "uarm.md").read_text()
    assert "prior: simulated(error_rate=0.1); prior top-1 swap_blocks 0.70" in table
    assert "| swap_blocks | 100 | llmxhrl | 4 | 0.75 |" in table
    assert "| swap_blocks | 100 | vanilla | 4 | 0.25 |" in table


def test_clip_estimator_reads_zones_from_patch_scores(tmp_path):
    """The patch-to-state logic with a stand-in scorer (real CLIP weights are not on this
    machine); a missing checkpoint fails with a message that names the fix."""
    from llmhrl.robot.estimators import ClipEstimator

    image = np.zeros((40, 160, 3), dtype=np.uint8)
    patches = {"A": (0, 0, 40, 40), "B": (0, 40, 40, 80), "C": (0, 80, 40, 120), "gripper": (0, 120, 40, 160)}
    image[:, 40:80, 0] = 255  # red in zone B
    image[:, 120:160, 1] = 255  # green in the gripper

    def scorer(crops, phrases):
        assert phrases == ClipEstimator.PHRASES and len(crops) == 4
        return np.array([[c[..., 0].mean(), c[..., 1].mean(), 1.0] for c in crops]) / 255.0

    est = ClipEstimator(tmp_path, camera=lambda: image, patches=patches, scorer=scorer)
    assert est.estimate() == (GREEN, 1, HELD)
    with pytest.raises(FileNotFoundError, match="no CLIP checkpoint.*manual estimator"):
        ClipEstimator(tmp_path / "none", camera=lambda: image, patches=patches)


def test_manual_estimator_asks_until_it_understands():
    from llmhrl.robot.estimators import ManualEstimator

    answers = iter(["x", "b", "H"])
    assert ManualEstimator(ask=lambda q: next(answers)).estimate() == (GREEN, 1, HELD)


def test_robot_loop_runs_a_trained_table_on_the_fake_arm(arm, tiny_cfg, tmp_path):
    """The trained greedy table drives the arm over the pty, skill by skill, until the blocks are
    swapped; the blocks' state comes from an estimator after every primitive."""
    import torch

    from llmhrl.robot.estimators import StateEstimator
    from llmhrl.robot.run import RealBlockWorld, run_policy
    from llmhrl.runner import build
    from llmhrl.runner.tabular import make_learner
    from llmhrl.runner.train import train

    cfg = tiny_cfg("env=uarm", "task=swap_blocks", "learner=qlearning", "prior=simulated",
                   "prior.error_rate=0.0", "train.episodes=60", "eval.episodes=5")
    assert train(cfg, tmp_path)["success_rate"] == 1.0
    learner = make_learner(cfg, 8)
    learner.load_state_dict(torch.load(tmp_path / "checkpoint.pt", weights_only=False)["learner"])
    driver, fake = arm()
    sim = make_task("swap_blocks", layout_seed=0).unwrapped  # the table's blocks
    sim.reset(seed=0)
    sim.set_state((driver.zone(), NOTHING, sim.loc[RED], sim.loc[GREEN]))

    class Table(StateEstimator):
        def estimate(self):
            return sim.holding, sim.loc[RED], sim.loc[GREEN]

    world = RealBlockWorld(driver, Table(), make_task("swap_blocks", layout_seed=0).unwrapped)
    real_step = world.step

    def step(a):  # the blocks move as the arm moves them
        sim.transition(a)
        real_step(a)

    world.step = step
    asked = []
    rng = np.random.default_rng(0)
    solved = run_policy(world, build.skill_library(cfg), lambda obs: learner.greedy(obs, rng),
                        lambda q: asked.append(q) or True, echo=lambda *_: None)
    assert solved and sim._solved() and 6 <= len(asked) <= 8  # three picks and places (and moves)
    assert sum(line == "M2231 V1" for line in fake.lines) == 3


def test_bench_of_a_block_world_task_reports_a_ratio():
    """`llmhrl bench --task swap_blocks` benchmarks the block world's own skills (it once drove
    them with MiniGrid's and crashed)."""
    from llmhrl.runner.bench import bench

    out = bench("swap_blocks", steps=300)
    assert out["task"] == "swap_blocks" and out["bare_steps_per_s"] > 0 and out["ratio"] > 0
