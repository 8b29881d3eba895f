# No prior (for methods that need none).
defaults:
  - /schema/prior/none@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: none
