"""The uArm's hard-coded skills (paper Sec. 4.4: "The robot is able to pick and place objects
from any of these zones. They are considered the low level skills and are hard-coded").

``pick red block`` / ``pick green block`` move the arm over the block's zone and grip it;
``place in zone a|b|c`` move over the zone and release the held block; ``move to zone a|b|c``
moves the arm. A pick with full hands or a place with empty hands or onto an occupied zone
(other than the tray's) fails at once. On the real arm each primitive is a G-code sequence
(:mod:`llmhrl.robot.uarm`); the same skill objects drive the simulator and the arm.
"""

from __future__ import annotations

from llmhrl.envs.uarm.blocks import GREEN, GRIP, HELD, MOVE_A, NOTHING, RED, RELEASE, WAIT, ZONES
from llmhrl.skills.base import Skill, SkillLibrary, SkillStatus


class Pick(Skill):
    def __init__(self, block: int, budget: int = 4):
        super().__init__(f"pick {'red' if block == RED else 'green'} block", budget)
        self.block = block

    def act(self, env):
        if env.holding == self.block:
            return SkillStatus.SUCCESS
        if env.holding != NOTHING or env.loc[self.block] == HELD:
            return SkillStatus.FAILURE
        zone = env.loc[self.block]
        if env.arm != zone:
            return MOVE_A + zone
        if self._tried:
            return SkillStatus.FAILURE  # under the other block on the tray
        self._tried = True
        return GRIP

    def begin(self, env):
        self._tried = False


class Place(Skill):
    def __init__(self, zone: int, budget: int = 4):
        super().__init__(f"place in zone {ZONES[zone].lower()}", budget)
        self.zone = zone

    def begin(self, env):
        self._held = env.holding

    def act(self, env):
        if self._held != NOTHING and env.holding == NOTHING:
            return SkillStatus.SUCCESS if env.loc[self._held] == self.zone else SkillStatus.FAILURE
        if env.holding == NOTHING:
            return SkillStatus.FAILURE
        occupied = env.blocks_in(self.zone) and not (env.has_tray and self.zone == env.tray_zone)
        if occupied:
            return SkillStatus.FAILURE
        if env.arm != self.zone:
            return MOVE_A + self.zone
        return RELEASE


class Move(Skill):
    def __init__(self, zone: int, budget: int = 2):
        super().__init__(f"move to zone {ZONES[zone].lower()}", budget)
        self.zone = zone

    def act(self, env):
        return SkillStatus.SUCCESS if env.arm == self.zone else MOVE_A + self.zone


def uarm_skills(budget: int = 4) -> SkillLibrary:
    skills = [Pick(RED, budget), Pick(GREEN, budget), *(Place(z, budget) for z in range(3)),
              *(Move(z, budget) for z in range(3))]
    return SkillLibrary(skills, noop_action=WAIT)
