# Planner skills: breadth-first-search controllers over the full grid (llmhrl/skills/minigrid.py,
# and each env's own planner library).
name: planner
