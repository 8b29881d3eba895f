# @package _global_
# The paper's uArm robot figure, in simulation: success after the paper's episode budgets
# (DeskCleanUp 100; SwapBlocks 100 and 300), llmxhrl against vanilla, tabular Q-learning, 20 seeds.
#   llmhrl train -m experiment=fig_uarm [prior=simulated]   then   llmhrl plot multirun/fig_uarm
defaults:
  - override /env: uarm
  - override /learner: qlearning
hydra:
  sweeper:
    params:
      task: desk_cleanup,swap_blocks
      method: llmxhrl,vanilla
      train.episodes: 100,300
      seed: range(20)
  sweep:
    dir: multirun/fig_uarm
    subdir: ${task.name}_${method.name}_${prior_tag:${prior.name},${oc.select:prior.error_rate,null},${method.use_prior},${oc.select:prior.answers,soft}}_ep${train.episodes}_seed${seed}
