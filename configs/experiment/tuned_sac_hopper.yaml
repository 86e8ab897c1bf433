# @package _global_
# SAC on hopper with many environments per seed and several updates per vectorised step
# (in the spirit of Brax's SAC settings: 128 environments, batch 512).
defaults:
  - override /algo: sac
  - override /env: hopper

seeds: 5
total_steps: 5000000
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
