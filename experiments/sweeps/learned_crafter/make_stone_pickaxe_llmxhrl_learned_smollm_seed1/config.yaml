seed: 1
train:
  env_steps: 500000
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
  every: 50000
  every_episodes: 30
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
  name: make_stone_pickaxe
  env: crafter
  env_steps: 500000
  episodes: null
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
  name: smollm
  path: null
  device: auto
  dtype: float32
  threads: null
  batch_size: 64
  soft: true
  calibrate: false
  skill_text: null
  cache: true
  cache_dir: null
  cache_size_gb: 2.0
  shipped: true
  answers: soft
learner:
  lr: 0.0003
  num_envs: 16
  rollout_len: 32
  epochs: 4
  minibatch_size: 256
  gamma: 0.997
  discount: smdp
  entropy_coeff: 0.01
  critic_coeff: 0.5
  max_grad_norm: 0.5
  hidden: 256
  embed_dim: 8
  word_dim: 16
  head_hidden: 64
  skill_head: true
  bootstrap_truncated: false
  gae_lambda: 0.95
  clip_epsilon: 0.2
  name: ppo
skills:
  name: learned
  weights: null
  sample: true
  escape: 1
  fight: true
  pretrain:
    types:
    - goto
    - pick
    - open_door
    - unlock
    - open_box
    out: runs/skills/minigrid
    env_steps: 1000000
    steps:
      open_box: 1500000
    finetune:
      types:
      - goto
      - pick
      env_steps: 500000
      roam: 0.5
    init_from: goto
    jobs: 1
    eval_episodes: 500
    shaping: 0.05
    step_cost: 0.0
    explore: 0.4
    roam: 0.0
    learner:
      lr: 0.0005
      num_envs: 16
      rollout_len: 64
      epochs: 4
      minibatch_size: 512
      gamma: 0.99
      gae_lambda: 0.95
      clip_epsilon: 0.2
      entropy_coeff: 0.01
      critic_coeff: 0.5
      max_grad_norm: 0.5
      hidden: 128
      embed_dim: 4
    crafter:
      types:
      - collect_wood
      - place_table
      - make_wood_pickaxe
      - collect_stone
      - make_stone_pickaxe
      out: runs/skills/crafter
      env_steps: 150000
      steps:
        collect_wood: 500000
        place_table: 20000
        make_wood_pickaxe: 150000
        collect_stone: 300000
        make_stone_pickaxe: 300000
      reuse: 4
      death_penalty: 1.0
      zombies: 0.5
      damage_penalty: 0.1
      night: 0.0
      defeat_reward: 0.0
      init_from:
        default: collect_wood
        make_stone_pickaxe: make_wood_pickaxe
      shaping: 0.02
      eval_episodes: 200
logger:
  name: jsonl
