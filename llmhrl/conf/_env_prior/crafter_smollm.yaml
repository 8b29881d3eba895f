# @package _global_
# prior=smollm on env=crafter: Hydra merges this file whenever both are chosen (conf/config.yaml:
# `optional _env_prior: ${env}_${prior}`). The answer map was chosen by the information measure of
# `llmhrl prior inspect` on held-out layout seeds 500000-500009, never a training or evaluation seed
# (experiments/answer_maps.py, table in docs/priors.md): no map carries information on MakeStonePickaxe (topk:1 0.01 nats, soft -0.02, zscore:1 -0.72): topk:1 is the least misleading.
# prior.answers=soft on the command line restores the model's P(yes) as F.
prior:
  answers: topk:1
