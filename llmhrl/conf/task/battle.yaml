# SkillHack Battle: PickUp the silver saber, Wield it, Fight and kill the monster with it.
defaults:
  - /schema/task/battle@_here_
  - _self_
name: battle
env: skillhack
env_steps: 200000
