# MiniGrid, fully observable 13x13 (paper Appendix A.1), with the planner skill library.
defaults:
  - /schema/env/minigrid@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: minigrid
skill_budget: 64      # primitive steps a skill may take before it reports "budget"
max_decisions: 24     # high-level decisions per episode before truncation
time_obs: false       # the high level also observes [decisions left, primitive steps so far // 100]

# The LLM prompt of this environment (paper Appendix "MiniGrid Prompts"). {skills} is filled
# with the first few skill descriptions of the library.
prompt:
  preamble: >-
    You are a 2D maze-solving agent with access to a variety of low-level skills such as
    {skills}... Answer each question with one word: Yes or No.
  listed_skills: 5
  # how prior=smollm writes a skill in its questions and in "So far:": phrase ("pick up the green
  # key") or paper (pick:green:key). Chosen by experiments/prior_variants.py on seeds 500000+:
  # top-1 paper / phrase: UnlockReach 0.25 / 0.25, KeyCorridor v0 0.29 / 0.33, v1 0.03 / 0.22
  skill_text: phrase
  examples:
    - {goal: "open the locked green door and go to the blue box", traj: "", skill: "pick:red:ball", answer: "No"}
    - {goal: "open the locked green door and go to the blue box", traj: "", skill: "goto:blue:box", answer: "No"}
    - {goal: "open the locked green door and go to the blue box", traj: "", skill: "pick:green:key", answer: "Yes"}
    - {goal: "open the locked green door and go to the blue box", traj: "pick:green:key", skill: "unlock:green:door", answer: "Yes"}
    - {goal: "open the locked green door and go to the blue box", traj: "pick:green:key, unlock:green:door", skill: "goto:red:box", answer: "No"}
    - {goal: "open the locked green door and go to the blue box", traj: "pick:green:key, unlock:green:door", skill: "goto:blue:box", answer: "Yes"}
  batched_instruction: >-
    Answer each of the {n} questions below with one line "<number>. Yes" or "<number>. No",
    in order, and nothing else.
