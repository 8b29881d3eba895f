# @package _global_
# MakeStonePickaxe on the learned Crafter skills (task=make_stone_pickaxe skills=learned): Hydra
# merges this file whenever both are chosen (conf/config.yaml: `optional _task_skills:
# ${task}_${skills}`), so `llmhrl train env=crafter task=make_stone_pickaxe skills=learned` runs the
# settings under which every prior, and vanilla, learned it on seeds 0-2 (docs/skills.md). A
# command-line override still wins (learner.gamma=0.99 task.env_steps=300000 restores the task's
# defaults); the planner skills and every other task keep the defaults.
task:
  # the learned skills take 65.6 primitive steps per episode under the oracle's plan, against the
  # planner skills' 33.9: a learning high level needs more than the task's default 300k
  env_steps: 500000
learner:
  # per primitive step: 0.99**65.6 leaves 0.52 of the reward at an episode's start, 0.997**65.6 0.82,
  # so a success's credit reaches the chain's first skills
  gamma: 0.997
  # a truncated episode (40 decisions or 1000 primitive steps) ends at value 0: with the bootstrap,
  # a policy that spends its decisions on skills that fail at once (one step each, no risk) is
  # valued as the state it stalls in, and seed 1 of vanilla and of the real LLM drifted there
  bootstrap_truncated: false
