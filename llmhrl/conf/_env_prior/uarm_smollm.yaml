# @package _global_
# prior=smollm on env=uarm: Hydra merges this file whenever both are chosen (conf/config.yaml:
# `optional _env_prior: ${env}_${prior}`). The answer map was chosen by the information measure of
# `llmhrl prior inspect` on held-out layout seeds 500000-500009, never a training or evaluation seed
# (experiments/answer_maps.py, table in docs/priors.md): every map of the model's P(yes) misleads on
# SwapBlocks and DeskCleanUp (soft -0.03 / -0.02 nats, topk:1 -0.19 / -0.19, zscore:1 -1.20 / -0.92);
# hard:0.5, the paper's answers, is No to every skill here: 0.00, a flat F that steers nothing.
# prior.answers=soft on the command line restores the model's P(yes) as F.
prior:
  answers: hard:0.5
