# @package _global_
# llmxhrl on the three MiniGrid tasks with the planner skills and with the learned (pretrained,
# frozen PPO) skills, at default budgets.
#   llmhrl train -m experiment=learned_skills [prior=simulated]   then   llmhrl plot multirun/learned_skills
hydra:
  sweeper:
    params:
      task: unlock_reach,key_corridor_v0,key_corridor_v1
      method: llmxhrl
      skills: planner,learned
      seed: range(3)
  sweep:
    dir: multirun/learned_skills
    subdir: ${task.name}_${method.name}_${skills.name}_${prior_tag:${prior.name},${oc.select:prior.error_rate,null},${method.use_prior},${oc.select:prior.answers,soft}}_seed${seed}
