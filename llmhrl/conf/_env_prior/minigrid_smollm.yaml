# @package _global_
# prior=smollm on env=minigrid: Hydra merges this file whenever both are chosen (conf/config.yaml:
# `optional _env_prior: ${env}_${prior}`). The answer map was chosen by the information measure of
# `llmhrl prior inspect` on held-out layout seeds 500000-500009, never a training or evaluation seed
# (experiments/answer_maps.py, table in docs/priors.md): zscore:1 gives the most over UnlockReach, KeyCorridor v0 and v1 (0.83 / 0.58 / 0.13 nats against soft's 0.11 / 0.10 / 0.04).
# prior.answers=soft on the command line restores the model's P(yes) as F.
prior:
  answers: zscore:1
