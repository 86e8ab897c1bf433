# @package _global_
# SAC on hopper with many environments per seed and several updates per vectorised step
# (in the spirit of Brax's SAC settings: 128 environments, batch 512).
defaults:
  - override /algo: sac
  - override /env: hopper

seeds: 5
total_steps: 5000000
env:
  # the constraint solver capped at 4 Newton and 8 line-search iterations, as in every GPU run of
  # this preset (the model files leave MuJoCo's 100 and 50; README, "The constraint solver's
  # limits": 3.1x to 4.7x faster per step on an H100)
  solver_iterations: 4
  ls_iterations: 8
algo:
  num_envs: 128
  updates_per_step: 16
  batch_size: 512
  learning_rate: 6.0e-4
  buffer_size: 1048576
  warmup_steps: 12800
  log_every: 12800
  eval_every: 10
  eval_episodes: 8
