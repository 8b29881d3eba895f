# A sweep on Slurm through submitit: one job per run, one CPU each.
#   llmhrl train -m hydra/launcher=slurm hydra.launcher.partition=cpu experiment=fig_minigrid
defaults:
  - submitit_slurm
timeout_min: 120
cpus_per_task: 1
mem_gb: 4
tasks_per_node: 1
array_parallelism: 64
partition: null
