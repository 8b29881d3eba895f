"""``llmhrl robot run``: a trained uArm policy (a Q-table) executed on the real arm, one skill
at a time with the operator's confirmation. The skills are the simulator's own objects; the
env they act on reads the arm's zone from its position report and the blocks from a state
estimator after every primitive.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from llmhrl.robot.estimators import StateEstimator
from llmhrl.robot.uarm import UArmDriver


class RealBlockWorld:
    """The block world's state interface (what the skills read) over the real arm."""

    def __init__(self, driver: UArmDriver, estimator: StateEstimator, task_env):
        self.driver, self.estimator, self.task = driver, estimator, task_env
        self.has_tray, self.tray_zone = task_env.has_tray, task_env.tray_zone
        self.refresh(start=True)  # the table as it is now is the episode's start

    def refresh(self, start: bool = False) -> None:
        holding, red, green = self.estimator.estimate()
        self.task.set_state((self.driver.zone(), holding, red, green), start=start)

    def __getattr__(self, name):  # arm, holding, loc, blocks_in, success, observe, caption
        return getattr(self.task, name)

    def step(self, action: int) -> None:
        self.driver.execute(int(action))
        self.refresh()


def run_policy(world: RealBlockWorld, library, choose: Callable, confirm: Callable[[str], bool],
               max_decisions: int = 20, echo=print) -> bool:
    """Run skills chosen by ``choose(obs)`` until the task is solved; each skill only after
    ``confirm``. Returns whether the task was solved."""
    for _ in range(max_decisions):
        if world.success:
            return True
        skill = library[choose(world.observe())]
        echo(world.caption())
        if not confirm(f"run '{skill.description}'?"):
            echo("stopped by the operator")
            return False
        skill.begin(world)
        for _ in range(skill.budget + 1):
            out = skill.act(world)
            if not isinstance(out, (int, np.integer)):
                echo(f"  {skill.description}: {out.value}")
                break
            world.step(out)
    return bool(world.success)

