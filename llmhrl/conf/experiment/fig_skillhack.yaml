# @package _global_
# The paper's SkillHack comparison (Fig. 4, left: Battle and FrozenLavaCross): llmxhrl, vanilla
# and oracle, the high level trained with the IMPALA-style learner as in the paper, 5 seeds.
#   llmhrl train -m experiment=fig_skillhack [prior=simulated]   then   llmhrl plot multirun/fig_skillhack
defaults:
  - override /env: skillhack
  - override /learner: impala
hydra:
  sweeper:
    params:
      task: battle,frozen_lava_cross
      method: llmxhrl,vanilla,oracle
      seed: range(5)
  sweep:
    dir: multirun/fig_skillhack
    # runs that build no prior (vanilla, oracle) share one directory across priors
    subdir: ${task.name}_${method.name}_${prior_tag:${prior.name},${oc.select:prior.error_rate,null},${method.use_prior},${oc.select:prior.answers,soft}}_seed${seed}
