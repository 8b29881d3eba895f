# Answers only from recorded responses: a file written by `llmhrl prior export` (prior.file) or
# a cache directory (prior.cache_dir). Makes no call; an unrecorded prompt stops the run.
# mode and soft must match the recording.
defaults:
  - /schema/prior/replay@_here_   # the typed schema (llmhrl/schema.py)
  - _llm
  - _self_
name: replay
file: null
model: null              # pick one recorded model when the file holds several
