# Any litellm provider string, e.g. prior.model=anthropic/claude-3-5-haiku-latest or
# groq/llama-3.1-8b-instant; litellm reads that provider's key variable (checked before training).
defaults:
  - /schema/prior/litellm@_here_   # the typed schema (llmhrl/schema.py)
  - _llm
  - _self_
name: litellm
model: ???
api_base: null
api_key_env: null
