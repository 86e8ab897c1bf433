# @package _global_
# SAC in the spirit of Brax's own SAC settings: 128 environments per seed, 16 updates of batch
# 512 per vectorised step, lr 6e-4. benchmarks/brax_compare.py runs Brax's trainer with the same
# numbers beside it; on its own it stays below the public 1M-step returns (docs/results.md).
defaults:
  - override /algo: sac
  - override /env: halfcheetah
  - override /solver: capped

preset: {name: brax_sac_halfcheetah, algos: [sac]}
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
