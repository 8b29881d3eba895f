# @package _global_
# The discount of a high-level transition, measured (learner.discount: smdp gamma**k against
# decision gamma): vanilla and llmxhrl with prior=minilm and prior=simulated (error rate 0.1),
# both discounts, seeds 0-4, at the task's default budget. One task per command; vanilla builds no
# prior, so its jobs of both priors share one directory per seed and discount and run once:
#   llmhrl train -m experiment=discount task=unlock_reach
#   llmhrl train -m experiment=discount task=key_corridor_v1 seed='range(3)'
#   llmhrl train -m experiment=discount env=uarm learner=qlearning task=swap_blocks seed='range(20)'
#   llmhrl train -m experiment=discount env=skillhack learner=impala task=battle
# then   llmhrl results multirun/discount --by learner.discount --out docs/results
hydra:
  sweeper:
    params:
      method: vanilla,llmxhrl
      prior: minilm,simulated
      learner.discount: smdp,decision
      seed: range(5)
  sweep:
    dir: multirun/discount
    subdir: ${task.name}_${method.name}${run_variant:${skills.name},${learner.name}}_${prior_tag:${prior.name},${oc.select:prior.error_rate,null},${method.use_prior},${oc.select:prior.answers,soft}}_${learner.discount}_seed${seed}
