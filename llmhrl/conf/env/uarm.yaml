# The uArm Swift Pro block tasks (paper Sec. 4.4), simulated; the same skills drive the real
# arm (llmhrl robot run, conf/robot/uarm.yaml).
defaults:
  - /schema/env/uarm@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: uarm
skill_budget: 4       # primitive arm motions a skill may take
max_decisions: 20     # high-level decisions per episode before truncation
time_obs: false       # the high level also observes [decisions left, primitive steps so far // 100]
game:                 # keyword arguments of the task env (llmhrl/envs/uarm/blocks.py)
  tray_zone: 2        # zone C holds the tray (DeskCleanUp)
  max_steps: 60       # primitive motions per episode
  layout_seed: ${seed}  # the blocks' placement, fixed per run (null: a new one every episode)

robot:                # the real arm (llmhrl robot run): mm in the arm's base frame
  zones: [[200.0, -100.0], [200.0, 0.0], [200.0, 100.0]]   # zone A, B, C centers (x, y)
  hover_z: 80.0       # travel height
  pick_z: 25.0        # suction cup on a block
  place_z: 35.0       # release height
  park: [150.0, 0.0, 120.0]
  speed: 5000.0       # mm/min
  workspace: {x: [100.0, 300.0], y: [-200.0, 200.0], z: [0.0, 150.0]}   # nothing outside is sent
  timeout: 10.0       # seconds to wait for the arm's answer

prompt:
  preamble: >-
    You are a robot arm over a table with three zones, A, B and C, with access to skills such
    as {skills}... Answer each question with one word: Yes or No.
  listed_skills: 8
  examples:
    - {goal: "stack the green block on the red block", traj: "", state: "The arm is over zone A, holding nothing; the red block is in zone B, the green block is in zone A.", skill: "pick green block", answer: "Yes"}
    - {goal: "stack the green block on the red block", traj: "", state: "The arm is over zone A, holding nothing; the red block is in zone B, the green block is in zone A.", skill: "place in zone c", answer: "No"}
    - {goal: "stack the green block on the red block", traj: "pick green block", state: "The arm is over zone A, holding the green block; the red block is in zone B, the green block is held by the arm.", skill: "place in zone b", answer: "Yes"}
  batched_instruction: >-
    Answer each of the {n} questions below with one line "<number>. Yes" or "<number>. No",
    in order, and nothing else.
