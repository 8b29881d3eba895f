# A sweep on Ray: an existing cluster at $RAY_ADDRESS (ray://head:10001 or auto), else a local
# Ray started for the sweep. One CPU per job (each run uses one torch thread).
#   RAY_ADDRESS=auto llmhrl train -m hydra/launcher=ray_cluster experiment=fig_minigrid
defaults:
  - ray
ray:
  init:
    address: ${oc.env:RAY_ADDRESS,null}
  remote:
    num_cpus: 1
