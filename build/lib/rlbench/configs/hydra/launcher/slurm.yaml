# @package hydra.launcher
# Sweeps on a Slurm cluster through hydra's submitit launcher (pip install -e ".[slurm]"):
#   python -m rlbench.run -m hydra/launcher=slurm hydra.launcher.partition=gpu \
#       algo=ppo,ppo_base,sac env=hopper,halfcheetah
# Each combination becomes one Slurm job (a job array); inside a job all seeds run in one program.
# nodes > 1 makes one job span several hosts: every task joins through jax.distributed (Slurm's
# variables are read by JAX itself) and the seeds are split over all the job's GPUs.
defaults:
  - submitit_slurm

timeout_min: 240          # Slurm's time limit per job
nodes: 1
tasks_per_node: 1         # one process per host; it drives every GPU of its host
gpus_per_node: 1
cpus_per_task: 16
mem_gb: 64
partition: null           # your cluster's GPU partition
account: null
signal_delay_s: 120
max_num_timeout: 0        # a job cut off at its limit is continued with resume=RUN_DIR
array_parallelism: 64
setup:                    # run before srun in the sbatch script
  - export JAX_DEFAULT_MATMUL_PRECISION=highest
  - export MUJOCO_GL=egl
