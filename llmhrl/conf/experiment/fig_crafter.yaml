# @package _global_
# The paper's Crafter comparison (Fig. 4, right: GetStone and MakeStonePickaxe), plus
# MakeWoodPickaxe: every task x method x 5 seeds at default budgets.
#   llmhrl train -m experiment=fig_crafter [prior=simulated]   then   llmhrl plot multirun/fig_crafter
defaults:
  - override /env: crafter
hydra:
  sweeper:
    params:
      task: make_wood_pickaxe,get_stone,make_stone_pickaxe
      method: llmxhrl,vanilla,shaped,oracle,saycan
      seed: range(5)
  sweep:
    dir: multirun/fig_crafter
    # runs that build no prior (vanilla, shaped, oracle) share one directory across priors
    subdir: ${task.name}_${method.name}_${prior_tag:${prior.name},${oc.select:prior.error_rate,null},${method.use_prior},${oc.select:prior.answers,soft}}_seed${seed}
