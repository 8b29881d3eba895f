# SkillHack FrozenLavaCross: PickUp the wand of cold or frost horn, freeze a bridge over the
# lava with it (ZapWandOfCold / ApplyFrostHorn), NavigateLava to the staircase.
defaults:
  - /schema/task/frozen_lava_cross@_here_
  - _self_
name: frozen_lava_cross
env: skillhack
env_steps: 100000
