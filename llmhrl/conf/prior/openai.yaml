# OpenAI chat models through litellm; the paper used gpt-3.5-turbo. The key is read from the
# environment variable named here, never from a config file.
defaults:
  - /schema/prior/openai@_here_   # the typed schema (llmhrl/schema.py)
  - _llm
  - _self_
name: openai
model: gpt-3.5-turbo
api_base: null
api_key_env: OPENAI_API_KEY
