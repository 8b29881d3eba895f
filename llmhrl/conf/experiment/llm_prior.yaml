# @package _global_
# The paper's claim re-tested with the real language model: llmxhrl with smollm (SmolLM2-135M-Instruct)
# in its env's answer map (conf/_env_prior/) and in soft (F = P(yes)), beside vanilla and llmxhrl with
# simulated(0.1), every run at one code version, each task at its default budget. The sweeps of the
# page docs/results/llm_prior.md (records in experiments/sweeps/llm_prior/):
#   llmhrl train -m experiment=llm_prior task=unlock_reach,key_corridor_v0 prior=smollm prior.answers=zscore:1,soft
#   llmhrl train -m experiment=llm_prior task=unlock_reach,key_corridor_v0 method=vanilla,llmxhrl prior=simulated
#   llmhrl train -m experiment=llm_prior env=skillhack learner=impala task=battle,frozen_lava_cross prior=smollm prior.answers=topk:3,soft seed='range(3)'
#   llmhrl train -m experiment=llm_prior env=uarm learner=qlearning task=swap_blocks prior=smollm prior.answers=hard:0.5,soft seed='range(20)'
#   llmhrl train -m experiment=llm_prior env=crafter task=make_stone_pickaxe prior=smollm prior.answers=topk:1,soft seed='range(3)'
# then   llmhrl results multirun/llm_prior --out docs/results
hydra:
  sweeper:
    params:
      method: llmxhrl
      seed: range(5)
  sweep:
    dir: multirun/llm_prior
    subdir: ${task.name}_${method.name}${run_variant:${skills.name},${learner.name}}_${prior_tag:${prior.name},${oc.select:prior.error_rate,null},${method.use_prior},${oc.select:prior.answers,soft}}_seed${seed}
