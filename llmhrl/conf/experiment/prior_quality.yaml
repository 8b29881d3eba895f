# @package _global_
# Beyond the paper: how good must the LLM be? The simulated prior's error rate against final
# success and steps to 90%, for llmxhrl and saycan, with vanilla as the floor (vanilla builds no
# prior, so its runs share one directory per seed and run once).
#   llmhrl train -m experiment=prior_quality   then   llmhrl plot multirun/prior_quality
defaults:
  - override /prior: simulated
hydra:
  sweeper:
    params:
      task: unlock_reach
      method: llmxhrl,saycan,vanilla
      prior.error_rate: 0.0,0.05,0.1,0.2,0.3
      seed: range(5)
  sweep:
    dir: multirun/prior_quality
    subdir: ${task.name}_${method.name}_${prior_tag:${prior.name},${prior.error_rate},${method.use_prior},${oc.select:prior.answers,soft}}_seed${seed}
