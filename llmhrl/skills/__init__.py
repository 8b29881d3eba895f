"""Skills (the paper's temporally extended low-level policies) and the option environment."""

from llmhrl.skills.base import Skill, SkillLibrary, SkillStatus

__all__ = ["Skill", "SkillLibrary", "SkillStatus"]
