# @package _global_
# The Switches task, llmxhrl with prior=rule against vanilla, 3 seeds:
#   llmhrl train -m --config-dir conf experiment=switches
defaults:
  - override /env: switches
  - override /task: switches
  - override /prior: rule
hydra:
  sweeper:
    params:
      method: vanilla,llmxhrl
      seed: range(3)
  sweep:
    dir: multirun/switches
    subdir: ${method.name}_seed${seed}
