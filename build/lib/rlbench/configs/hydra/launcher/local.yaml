# @package hydra.launcher
# The same submitit path as configs/hydra/launcher/slurm.yaml, on this machine (no Slurm needed):
#   python -m rlbench.run -m hydra/launcher=local algo=ppo,sac env=pointmass
defaults:
  - submitit_local

timeout_min: 60
tasks_per_node: 1
gpus_per_node: 0
cpus_per_task: 2
