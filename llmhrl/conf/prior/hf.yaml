# A causal language model in a local directory, through transformers: P(Yes) against P(No)
# from the next-token logits, in batches. prior.path=/path/to/model (no download at run time).
defaults:
  - /schema/prior/hf@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: hf
path: ???
soft: false              # F = P(yes) / (P(yes) + P(no)); else F = 1 if P(yes) > P(no)
batch_size: 16
max_length: 2048         # prompts are truncated from the left beyond this many tokens
answers: soft          # how the answers become F, after the cache (llmhrl/priors/mappings.py): soft
                       # F = P(yes) | hard:T  F = P(yes) > T | topk:K  Yes to the K most likely skills |
                       # zscore:S  S * (P - mean) / std within the decision
