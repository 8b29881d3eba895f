# An OpenAI-compatible server with no key: vLLM, llama.cpp's server, Ollama's /v1.
#   llmhrl train prior=local prior.api_base=http://host:8000/v1 prior.model=NAME
defaults:
  - /schema/prior/local@_here_   # the typed schema (llmhrl/schema.py)
  - _llm
  - _self_
name: local
model: ???
api_base: http://127.0.0.1:8000/v1
api_key_env: null
