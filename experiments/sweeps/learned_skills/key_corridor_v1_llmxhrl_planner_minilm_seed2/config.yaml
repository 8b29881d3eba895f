env:
  name: minigrid
  skill_budget: 64
  max_decisions: 24
  time_obs: false
  prompt:
    preamble: 'You are a 2D maze-solving agent with access to a variety of low-level
      skills such as {skills}... Answer each question with one word: Yes or No.'
    listed_skills: 5
    skill_text: phrase
    examples:
    - goal: open the locked green door and go to the blue box
      traj: ''
      skill: pick:red:ball
      answer: 'No'
    - goal: open the locked green door and go to the blue box
      traj: ''
      skill: goto:blue:box
      answer: 'No'
    - goal: open the locked green door and go to the blue box
      traj: ''
      skill: pick:green:key
      answer: 'Yes'
    - goal: open the locked green door and go to the blue box
      traj: pick:green:key
      skill: unlock:green:door
      answer: 'Yes'
    - goal: open the locked green door and go to the blue box
      traj: pick:green:key, unlock:green:door
      skill: goto:red:box
      answer: 'No'
    - goal: open the locked green door and go to the blue box
      traj: pick:green:key, unlock:green:door
      skill: goto:blue:box
      answer: 'Yes'
    batched_instruction: Answer each of the {n} questions below with one line "<number>.
      Yes" or "<number>. No", in order, and nothing else.
task:
  name: key_corridor_v1
  env: minigrid
  env_steps: 1200000
  max_decisions: 96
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
  name: minilm
  done_rank: 2
  constraint_threshold: 0.75
  yes_margin: 0.05
  answers: soft
learner:
  name: ppo
  lr: 0.0003
  num_envs: 16
  rollout_len: 32
  epochs: 4
  minibatch_size: 256
  gamma: 0.99
  discount: decision
  gae_lambda: 0.95
  clip_epsilon: 0.2
  entropy_coeff: 0.01
  critic_coeff: 0.5
  max_grad_norm: 0.5
  hidden: 256
  embed_dim: 8
  word_dim: 16
  skill_head: true
  head_hidden: 64
  bootstrap_truncated: true
skills:
  name: planner
logger:
  name: jsonl
seed: 2
train:
  env_steps: 1200000
  episodes: null
  device: auto
  torch_threads: 1
  checkpoint_every: 5
  checkpoint_interval_s: 30
  progress: false
  force: false
eval:
  episodes: 100
  greedy: false
  batch: 16
  every: 0
  every_episodes: 20
