# Weights & Biases. auto: online when you are logged in (WANDB_API_KEY or `wandb login`),
# otherwise offline (sync later with `wandb sync`). Sweeps are grouped by sweep directory, and
# each run is named by its overrides.
defaults:
  - /schema/logger/wandb@_here_
  - _self_
name: wandb
project: llmhrl
mode: auto            # auto | offline | online | disabled
