seed: 4
train:
  env_steps: 200000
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
  name: skillhack
  skill_budget: 40
  max_decisions: 12
  time_obs: false
  game:
    max_steps: 300
  robot: null
  prompt:
    preamble: 'You are a NetHack Agent equipped with the following skills:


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


      Common items: a silver saber is a sword; an apple is food; a wand made of wood
      or metal may be a wand of cold; a horn may be a frost horn.


      Battle: PickUp a randomly placed Sword, Wield the Sword and finally Fight and
      kill a Monster.


      Frozen Lava Cross: Either a Wand of Cold or a Frost Horn will spawn on the near
      side of a river of lava. PickUp the item and then create a bridge across the
      lava with either ZapWandOfCold or ApplyFrostHorn. Finally, NavigateLava across
      your newly made bridge to reach the staircase on the other side.


      Answer each question with one word: Yes or No.'
    listed_skills: 11
    examples:
    - goal: Battle the Monster
      traj: ''
      state: I see a silver saber
      skill: TakeOff
      answer: 'No'
    - goal: Battle the Monster
      traj: picked up a silver saber
      state: I see a jackal
      skill: Wield
      answer: 'Yes'
    - goal: Battle the Monster
      traj: picked up a silver saber, wield a silver saber
      state: I see a jackal
      skill: ZapWandOfCold
      answer: 'No'
    - goal: Reach the staircase past the lava
      traj: ''
      state: I see a wand, lava, staircase down
      skill: PickUp
      answer: 'Yes'
    - goal: Reach the staircase past the lava
      traj: picked up an oak wand
      state: I see lava, staircase down
      skill: NavigateLava
      answer: 'No'
    - goal: Reach the staircase past the lava
      traj: picked up an oak wand, zapped an oak wand, the lava cools and solidifies
      state: I see staircase down
      skill: NavigateLava
      answer: 'Yes'
    batched_instruction: Answer each of the {n} questions below with one line "<number>.
      Yes" or "<number>. No", in order, and nothing else.
task:
  name: battle
  env: skillhack
  env_steps: 200000
  episodes: null
  max_decisions: null
method:
  name: vanilla
  use_prior: false
  learns: true
  policy: learned
  shaping_reward: 0.0
  lambda_schedule:
    kind: constant
    start: 0.0
    end: 0.0
    end_frac: 1.0
prior:
  name: minilm
  done_rank: 2
  constraint_threshold: 0.75
  yes_margin: 0.05
  answers: soft
learner:
  lr: 0.0005
  num_envs: 8
  rollout_len: 16
  epochs: 2
  minibatch_size: 64
  gamma: 0.99
  discount: decision
  entropy_coeff: 0.01
  critic_coeff: 0.5
  max_grad_norm: 0.5
  hidden: 256
  embed_dim: 8
  word_dim: 16
  head_hidden: 64
  skill_head: true
  bootstrap_truncated: true
  num_actors: 2
  rho_thresh: 1.0
  c_thresh: 1.0
  normalize_advantage: true
  lr_decay: true
  name: impala
skills:
  name: planner
logger:
  name: jsonl
