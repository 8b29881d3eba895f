# Weights & Biases, offline by default (sync later with `wandb sync`).
name: wandb
project: llmhrl
mode: offline         # offline | online | disabled
