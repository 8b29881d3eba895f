seed: 16
train:
  env_steps: null
  episodes: 100
  device: auto
  torch_threads: 1
  checkpoint_every: 5
  checkpoint_interval_s: 30.0
  progress: false
  force: false
eval:
  episodes: 100
  greedy: false
  batch: 16
  every: 0
  every_episodes: 20
env:
  name: uarm
  skill_budget: 4
  max_decisions: 20
  time_obs: false
  game:
    tray_zone: 2
    max_steps: 60
    layout_seed: 16
  robot:
    zones:
    - - 200.0
      - -100.0
    - - 200.0
      - 0.0
    - - 200.0
      - 100.0
    hover_z: 80.0
    pick_z: 25.0
    place_z: 35.0
    park:
    - 150.0
    - 0.0
    - 120.0
    speed: 5000.0
    workspace:
      x:
      - 100.0
      - 300.0
      'y':
      - -200.0
      - 200.0
      z:
      - 0.0
      - 150.0
    timeout: 10.0
  prompt:
    preamble: 'You are a robot arm over a table with three zones, A, B and C, with
      access to skills such as {skills}... Answer each question with one word: Yes
      or No.'
    listed_skills: 8
    examples:
    - goal: stack the green block on the red block
      traj: ''
      state: The arm is over zone A, holding nothing; the red block is in zone B,
        the green block is in zone A.
      skill: pick green block
      answer: 'Yes'
    - goal: stack the green block on the red block
      traj: ''
      state: The arm is over zone A, holding nothing; the red block is in zone B,
        the green block is in zone A.
      skill: place in zone c
      answer: 'No'
    - goal: stack the green block on the red block
      traj: pick green block
      state: The arm is over zone A, holding the green block; the red block is in
        zone B, the green block is held by the arm.
      skill: place in zone b
      answer: 'Yes'
    batched_instruction: Answer each of the {n} questions below with one line "<number>.
      Yes" or "<number>. No", in order, and nothing else.
task:
  name: swap_blocks
  env: uarm
  env_steps: null
  episodes: 100
  max_decisions: null
method:
  name: llmxhrl
  use_prior: true
  learns: true
  policy: learned
  shaping_reward: 0.0
  lambda_schedule:
    kind: linear
    start: 1.0
    end: 0.0
    end_frac: 0.8
prior:
  name: simulated
  error_rate: 0.1
  seed: 0
  answers: soft
learner:
  alpha: 0.5
  gamma: 0.95
  temperature: 0.1
  state_key: state
  discount: smdp
  name: qlearning
skills:
  name: planner
logger:
  name: jsonl
