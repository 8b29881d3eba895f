# metrics.jsonl only.
defaults:
  - /schema/logger/jsonl@_here_
  - _self_
name: jsonl
