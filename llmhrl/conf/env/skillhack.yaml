# SkillHack on MiniHack (paper Sec. 4.2): NetHack levels, the paper's eleven skills played as
# NetHack commands, l_traj in the game's words ("picked up a silver saber, wield a silver saber").
defaults:
  - /schema/env/skillhack@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: skillhack
skill_budget: 40      # keystrokes a skill may take before it reports "budget"
max_decisions: 12     # high-level decisions per episode before truncation
time_obs: false       # the high level also observes [decisions left, primitive steps so far // 100]
game:                 # keyword arguments of the task env (llmhrl/envs/skillhack/tasks.py)
  max_steps: 300      # keystrokes per episode (MiniHack's max_episode_steps)

# The paper's SkillHack prompt (Appendix "SkillHack Prompts"): the skill list with the
# appendix's descriptions, the tasks' descriptions, then its few-shot examples. "So far" is what
# the last skills did, in NetHack's words; "Observation" is what the hero sees.
prompt:
  preamble: |-
    You are a NetHack Agent equipped with the following skills:

    ApplyFrostHorn: Use a frost horn to freeze some lava.
    Eat: Eat an apple.
    Fight: Hit a monster.
    NavigateLava: Reach the staircase past random lava patches.
    PickUp: Pick up a random item.
    PutOn: Put on an amulet or towel.
    TakeOff: Take off clothes.
    Unlock: Use a key to unlock a locked door.
    Wear: Wear a robe.
    Wield: Wield a sword.
    ZapWandOfCold: Use a wand of cold to freeze lava.

    Common items: a silver saber is a sword; an apple is food; a wand made of wood or metal may be a wand of cold; a horn may be a frost horn.

    Battle: PickUp a randomly placed Sword, Wield the Sword and finally Fight and kill a Monster.

    Frozen Lava Cross: Either a Wand of Cold or a Frost Horn will spawn on the near side of a river of lava. PickUp the item and then create a bridge across the lava with either ZapWandOfCold or ApplyFrostHorn. Finally, NavigateLava across your newly made bridge to reach the staircase on the other side.

    Answer each question with one word: Yes or No.
  listed_skills: 11
  examples:
    - {goal: "Battle the Monster", traj: "", state: "I see a silver saber", skill: "TakeOff", answer: "No"}
    - {goal: "Battle the Monster", traj: "picked up a silver saber", state: "I see a jackal", skill: "Wield", answer: "Yes"}
    - {goal: "Battle the Monster", traj: "picked up a silver saber, wield a silver saber", state: "I see a jackal", skill: "ZapWandOfCold", answer: "No"}
    - {goal: "Reach the staircase past the lava", traj: "", state: "I see a wand, lava, staircase down", skill: "PickUp", answer: "Yes"}
    - {goal: "Reach the staircase past the lava", traj: "picked up an oak wand", state: "I see lava, staircase down", skill: "NavigateLava", answer: "No"}
    - {goal: "Reach the staircase past the lava", traj: "picked up an oak wand, zapped an oak wand, the lava cools and solidifies", state: "I see staircase down", skill: "NavigateLava", answer: "Yes"}
  batched_instruction: >-
    Answer each of the {n} questions below with one line "<number>. Yes" or "<number>. No",
    in order, and nothing else.
