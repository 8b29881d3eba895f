site_name: llmhrl
site_description: LLM-augmented hierarchical agents, for RL researchers
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
hooks:
  - docs/hooks.py
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences
extra_javascript:
  - https://unpkg.com/mathjax@3/es5/tex-mml-chtml.js
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - The method: method.md
  - Environments:
      - MiniGrid: envs/minigrid.md
      - Crafter: envs/crafter.md
      - SkillHack: envs/skillhack.md
      - uArm: envs/uarm.md
  - Priors: priors.md
  - Learned skills: skills.md
  - Sweeps and clusters: sweeps.md
  - Add your own task, prior or skills: extending.md
  - Reproducing the figures: reproduce.md
  - Design choices: design.md
  - Performance: performance.md
  - Results: results.md
  - Reference:
      - CLI: reference/cli.md
      - Configuration: reference/config.md
      - Code layout: layout.md
