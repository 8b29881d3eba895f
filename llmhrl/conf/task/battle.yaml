# SkillHack Battle: PickUp the silver saber, Wield it, Fight and kill the monster with it.
name: battle
env: skillhack
env_steps: 200000
