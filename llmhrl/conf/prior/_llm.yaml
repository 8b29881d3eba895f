# Shared by the language-model priors (openai, litellm, local, replay); not a prior by itself.
mode: per_skill          # per_skill: one question per skill (paper) | batched: one request per decision
soft: false              # F = P(yes) from the first answer token's log-probabilities where returned
temperature: 0.0
max_tokens: 3            # per-skill answers are one word
batched_max_tokens: 512
timeout: 30              # seconds per request
retries: 4               # on timeouts, 429, 5xx and refused connections, with backoff
backoff: 1.0             # seconds before the first retry, doubled each time ...
max_backoff: 30          # ... up to this
on_failure: stop         # stop: the run stops (checkpoint intact) | skip: train on without the prior
unparsed_value: 0.0      # F for an answer that is neither yes nor no (counted and logged)
concurrency: 4           # parallel requests per decision in per-skill mode
cache: true              # shared disk cache of responses (diskcache)
cache_dir: null          # default: $LLMHRL_CACHE_DIR, else the user's cache dir (~/.cache/llmhrl/prior)
cache_size_gb: 2
preflight: true          # check the key / reach the server before training starts
verbose: false           # true: litellm's own INFO log (4 lines per request); else its WARNINGs only
answers: soft          # how the answers become F, after the cache (llmhrl/priors/mappings.py): soft
                       # F = P(yes) | hard:T  F = P(yes) > T | topk:K  Yes to the K most likely skills |
                       # zscore:S  S * (P - mean) / std within the decision
