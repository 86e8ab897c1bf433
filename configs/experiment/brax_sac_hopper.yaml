# @package _global_
# SAC on hopper in the spirit of Brax's SAC settings: 128 environments per seed, 16 updates of
# batch 512 per vectorised step, lr 6e-4. This was `tuned_sac_hopper` until session 23, and the
# Brax side-by-side (benchmarks/brax_compare.py) still runs it; its GPU runs fell short of the
# public returns at 1M steps (README), so the tuned preset is now the 64 x 64 form.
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
