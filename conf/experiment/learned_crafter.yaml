# @package _global_
# The paper's Crafter setting: the high level over the learned (pretrained, frozen PPO) pickaxe
# skills on MakeStonePickaxe, llmxhrl beside vanilla on the same skills, at the default budget.
#   llmhrl train -m experiment=learned_crafter [prior=simulated prior.error_rate=0.1]
#   then   llmhrl plot multirun/learned_crafter
defaults:
  - override /env: crafter
  - override /skills: learned
# A truncated episode (40 decisions or 1000 primitive steps) ends at value 0: with the bootstrap,
# a policy that spends its decisions on skills that fail at once (one step each, no risk) is valued
# as the state it stalls in, and seed 1 of vanilla and of the real LLM drifted there and stayed
learner:
  bootstrap_truncated: false
hydra:
  sweeper:
    params:
      task: make_stone_pickaxe
      method: llmxhrl,vanilla
      seed: range(3)
  sweep:
    dir: multirun/learned_crafter
    # vanilla builds no prior: one directory across priors
    subdir: ${task.name}_${method.name}_${skills.name}_${prior_tag:${prior.name},${oc.select:prior.error_rate,null},${method.use_prior}}_seed${seed}
