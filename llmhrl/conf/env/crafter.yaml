# Crafter 1.8.3, the paper's easier variant (Sec. 4.3: "slowing down health degradation and
# having fewer dangers to fight"), stepped without rendering; planner skills over the map.
defaults:
  - /schema/env/crafter@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: crafter
skill_budget: 120     # primitive steps a skill may take before it reports "budget"
max_decisions: 40     # high-level decisions per episode before truncation
time_obs: false       # the high level also observes [decisions left, primitive steps so far // 100]
game:                 # keyword arguments of the task env (llmhrl/envs/crafter/tasks.py)
  area: 64            # world size (crafter's own: 64)
  length: 1000        # primitive steps per episode
  life_rate: 0.5      # speed of hunger, thirst, fatigue and of the health they cost (crafter: 1)
  zombie_rate: 0.3    # zombies spawned and generated, relative to crafter's (fewer dangers)
  skeleton_rate: 1.0  # skeletons in caves, relative to crafter's
  fast_worldgen: true # crafter's generator over numpy noise (3x faster reset); false: crafter's own

# The LLM prompt of this environment: the paper's format with Crafter's own examples (a wood
# sword, not one of the tasks), each with the captioned state ("Observation:"), as in ELLM.
prompt:
  preamble: >-
    You are an agent in Crafter, a 2D version of Minecraft, with access to a variety of
    low-level skills such as {skills}... Answer each question with one word: Yes or No.
  listed_skills: 5
  examples:
    - {goal: "make a wood sword", traj: "", state: "Near you: tree, water. You have nothing.", skill: "drink water", answer: "No"}
    - {goal: "make a wood sword", traj: "", state: "Near you: tree, water. You have nothing.", skill: "collect wood", answer: "Yes"}
    - {goal: "make a wood sword", traj: "collect wood, collect wood", state: "Near you: tree. You have: 2 wood.", skill: "place table", answer: "Yes"}
    - {goal: "make a wood sword", traj: "collect wood, place table", state: "Near you: table, tree. You have nothing.", skill: "make wood sword", answer: "No"}
    - {goal: "make a wood sword", traj: "collect wood, place table", state: "Near you: table, tree. You have nothing.", skill: "collect wood", answer: "Yes"}
    - {goal: "make a wood sword", traj: "place table, collect wood", state: "Near you: table, tree. You have: 1 wood.", skill: "make wood sword", answer: "Yes"}
  batched_instruction: >-
    Answer each of the {n} questions below with one line "<number>. Yes" or "<number>. No",
    in order, and nothing else.
