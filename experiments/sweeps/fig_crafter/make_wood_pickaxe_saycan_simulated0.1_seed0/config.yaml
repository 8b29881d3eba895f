seed: 0
train:
  env_steps: 150000
  episodes: null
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
  name: crafter
  skill_budget: 120
  max_decisions: 40
  time_obs: false
  game:
    area: 64
    length: 1000
    life_rate: 0.5
    zombie_rate: 0.3
    skeleton_rate: 1.0
    fast_worldgen: true
  robot: null
  prompt:
    preamble: 'You are an agent in Crafter, a 2D version of Minecraft, with access
      to a variety of low-level skills such as {skills}... Answer each question with
      one word: Yes or No.'
    listed_skills: 5
    examples:
    - goal: make a wood sword
      traj: ''
      state: 'Near you: tree, water. You have nothing.'
      skill: drink water
      answer: 'No'
    - goal: make a wood sword
      traj: ''
      state: 'Near you: tree, water. You have nothing.'
      skill: collect wood
      answer: 'Yes'
    - goal: make a wood sword
      traj: collect wood, collect wood
      state: 'Near you: tree. You have: 2 wood.'
      skill: place table
      answer: 'Yes'
    - goal: make a wood sword
      traj: collect wood, place table
      state: 'Near you: table, tree. You have nothing.'
      skill: make wood sword
      answer: 'No'
    - goal: make a wood sword
      traj: collect wood, place table
      state: 'Near you: table, tree. You have nothing.'
      skill: collect wood
      answer: 'Yes'
    - goal: make a wood sword
      traj: place table, collect wood
      state: 'Near you: table, tree. You have: 1 wood.'
      skill: make wood sword
      answer: 'Yes'
    batched_instruction: Answer each of the {n} questions below with one line "<number>.
      Yes" or "<number>. No", in order, and nothing else.
task:
  name: make_wood_pickaxe
  env: crafter
  env_steps: 150000
  episodes: null
  max_decisions: null
method:
  name: saycan
  use_prior: true
  learns: false
  policy: saycan
  shaping_reward: 0.0
  lambda_schedule:
    kind: constant
    start: 1.0
    end: 1.0
    end_frac: 1.0
prior:
  name: simulated
  error_rate: 0.1
  seed: 0
  answers: soft
learner:
  lr: 0.0003
  num_envs: 16
  rollout_len: 32
  epochs: 4
  minibatch_size: 256
  gamma: 0.99
  discount: smdp
  entropy_coeff: 0.01
  critic_coeff: 0.5
  max_grad_norm: 0.5
  hidden: 256
  embed_dim: 8
  word_dim: 16
  head_hidden: 64
  skill_head: true
  bootstrap_truncated: true
  gae_lambda: 0.95
  clip_epsilon: 0.2
  name: ppo
skills:
  name: planner
logger:
  name: jsonl
