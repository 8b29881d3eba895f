# @package _global_
# The paper's MiniGrid comparison: every task x method x 5 seeds at default budgets.
#   llmhrl train -m experiment=fig_minigrid [prior=simulated]   then   llmhrl plot multirun/fig_minigrid
# The sweep directory is fixed, so a re-run skips finished jobs and resumes interrupted ones.
hydra:
  sweeper:
    params:
      task: unlock_reach,key_corridor_v0,key_corridor_v1
      method: llmxhrl,vanilla,shaped,oracle,saycan
      seed: range(5)
  sweep:
    dir: multirun/fig_minigrid
    # runs that build no prior (vanilla, shaped, oracle) share one directory across priors
    subdir: ${task.name}_${method.name}_${prior_tag:${prior.name},${oc.select:prior.error_rate,null},${method.use_prior},${oc.select:prior.answers,soft}}_seed${seed}
