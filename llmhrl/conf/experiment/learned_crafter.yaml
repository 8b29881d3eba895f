# @package _global_
# The paper's Crafter setting: the high level over the learned (pretrained, frozen PPO) pickaxe
# skills on MakeStonePickaxe, llmxhrl beside vanilla on the same skills, at the settings that
# conf/_task_skills/make_stone_pickaxe_learned.yaml gives this task on these skills.
#   llmhrl train -m experiment=learned_crafter [prior=simulated prior.error_rate=0.1]
#   then   llmhrl plot multirun/learned_crafter
defaults:
  - override /env: crafter
  - override /skills: learned
hydra:
  sweeper:
    params:
      task: make_stone_pickaxe
      method: llmxhrl,vanilla
      seed: range(3)
  sweep:
    dir: multirun/learned_crafter
    # vanilla builds no prior: one directory across priors
    subdir: ${task.name}_${method.name}_${skills.name}_${prior_tag:${prior.name},${oc.select:prior.error_rate,null},${method.use_prior},${oc.select:prior.answers,soft}}_seed${seed}
