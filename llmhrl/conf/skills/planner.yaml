# Planner skills: breadth-first-search controllers over the full grid (llmhrl/skills/minigrid.py,
# and each env's own planner library).
defaults:
  - /schema/skills/planner@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: planner
