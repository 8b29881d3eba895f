# Learned skills: frozen PPO policies, one per skill type. MiniGrid: GoToObject, PickupObject,
# OpenDoor, UnlockDoor, OpenBox, conditioned on the object type and color (llmhrl/skills/learned.py);
# Crafter: the pickaxe chain's five skills (llmhrl/skills/learned_crafter.py). Same descriptions,
# preconditions and completion tests as the planner skills they replace.
defaults:
  - /schema/skills/learned@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: learned
weights: null        # directory of <type>.npz/.json; null: the weights shipped in llmhrl/skills/weights/<env>
sample: true         # sample primitive actions from the policy (argmax can loop forever)
escape: 1            # from this many returns to a pose (Crafter: an observation) within one call on,
                     # sample at temperature 1 + returns there (a memoryless policy's cycles); null: off
fight: true          # Crafter: while a zombie is next to the player, a rule faces it and hits it instead of
                     # the policy (llmhrl/skills/learned_crafter.py, fight_zombie; docs/skills.md)

# llmhrl skills pretrain env=minigrid [skills.pretrain.types=[goto]] [skills.pretrain.out=DIR]
pretrain:
  types: [goto, pick, open_door, unlock, open_box]
  out: runs/skills/minigrid   # <out>/<type>/: metrics.jsonl, checkpoint.pt, <type>.npz, <type>.json
  env_steps: 1000000  # primitive steps per skill type
  steps: {open_box: 1500000}   # per-type budgets that replace env_steps (OpenBox learned slowest)
  finetune:           # then, for these types, this many more steps from starts roamed with this chance
    types: [goto, pick]
    env_steps: 500000
    roam: 0.5
  init_from: goto     # later types start their observation trunk from this type's (shared navigation);
                      # a mapping {default: T, <type>: T2, ...} picks one per type
  jobs: 1             # types trained side by side (worker processes); a type waits for its init_from
                      # source; train.torch_threads=auto then gives each cores // jobs threads
  eval_episodes: 500  # fresh sub-task episodes for the success rate written beside the weights
  shaping: 0.05       # potential-based shaping per step of planner distance to the target
  step_cost: 0.0      # reward per step (the shaping already prefers short paths)
  explore: 0.4        # chance that a sub-task of a start's prefix is a random skill instead of the
                      # oracle's (states an exploring high level reaches: defective keys, wrong rooms)
  roam: 0.0           # MiniGrid: chance that a start then opens doors at random and puts the agent on
                      # any cell it can walk to (room-to-room paths a wandering high level needs)
  learner:            # PPO (the high-level learner's code) on sub-task episodes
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
  crafter:            # env=crafter: these replace the settings above
    types: [collect_wood, place_table, make_wood_pickaxe, collect_stone, make_stone_pickaxe]
    out: runs/skills/crafter
    env_steps: 150000
    steps: {collect_wood: 500000, place_table: 20000, make_wood_pickaxe: 150000, collect_stone: 300000, make_stone_pickaxe: 300000}
                      # place table: one action; make wood pickaxe with the compass: training success 0.99 by 125k
    reuse: 4          # episodes started from each played-to-the-skill world (a copy each)
    death_penalty: 1.0   # reward on dying (without it, collect stone and make stone pickaxe walked into lava)
    zombies: 0.5      # chance that a start gets one or two zombies nearby (what long high-level episodes meet)
    damage_penalty: 0.1  # reward per health point lost
    night: 0.0        # chance that a start's world clock is a random time of day, the dark's zombies
                      # spawned (a learning high level's episodes run into the night)
    defeat_reward: 0.0   # reward per zombie defeated (one that follows the player hits it through the
                      # next skills, which the skill's own damage penalty does not see)
    init_from: {default: collect_wood, make_stone_pickaxe: make_wood_pickaxe}   # both walk to a table
    shaping: 0.02     # per step of distance to the nearest target material (tree, stone, table)
    eval_episodes: 200
