# @package _global_
# prior=smollm on env=skillhack: Hydra merges this file whenever both are chosen (conf/config.yaml:
# `optional _env_prior: ${env}_${prior}`). The answer map was chosen by the information measure of
# `llmhrl prior inspect` on held-out layout seeds 500000-500009, never a training or evaluation seed
# (experiments/answer_maps.py, table in docs/priors.md): topk:3 gives the most over Battle and FrozenLavaCross (0.35 / -0.05 nats against soft's 0.06 / -0.01; zscore:1 0.47 / -0.76).
# prior.answers=soft on the command line restores the model's P(yes) as F.
prior:
  answers: topk:3
