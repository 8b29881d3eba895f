# NOT a language model: the task's oracle plan, each yes/no answer flipped with error_rate.
defaults:
  - /schema/prior/simulated@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: simulated
error_rate: 0.1
seed: 0
answers: soft          # how the answers become F, after the cache (llmhrl/priors/mappings.py): soft
                       # F = P(yes) | hard:T  F = P(yes) > T | topk:K  Yes to the K most likely skills |
                       # zscore:S  S * (P - mean) / std within the decision
