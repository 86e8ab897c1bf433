# @package _global_
# SAC on hopper with 64 environments per seed and 64 updates per vectorised step: the study's
# hyperparameters (configs/algo/sac.yaml: lr 3e-4, batch 256, buffer 1M, one update per
# environment step) with the samples collected from parallel environments, as the study grid
# runs them. The tuned preset since session 23 (before: the 128-environment Brax-like form, now
# experiment=brax_sac_hopper, which stayed below the public returns at 1M steps).
# Measured on the GPU as call Q's SAC Hopper line (benchmarks/runs_gpu_q.txt,
# paper_sac_hopper_x64_4x8; H100, sharing it with the tuned PPO Hopper): 2,791 +- 809 at 832k
# steps, above SB3's 2,326 and CleanRL's 2,310 +- 343 at 1M; 1M itself not reached.
defaults:
  - override /algo: sac
  - override /env: hopper

seeds: 5
total_steps: 1000000
env:
  # the constraint solver capped at 4 Newton and 8 line-search iterations, as in every GPU run of
  # this configuration (the model files leave MuJoCo's 100 and 50; README, "The constraint
  # solver's limits": 3.1x to 4.7x faster per step on an H100)
  solver_iterations: 4
  ls_iterations: 8
algo:
  num_envs: 64
  updates_per_step: 64
  warmup_steps: 6400
  log_every: 6400
  eval_every: 26
