"""SkillHack tasks on MiniHack (paper Sec. 4.2): Battle and FrozenLavaCross."""
