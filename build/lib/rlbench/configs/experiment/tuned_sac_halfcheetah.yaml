# @package _global_
# The study's SAC hyperparameters (algo=sac: lr 3e-4, batch 256, 1M buffer, one gradient update
# per environment step) with the samples collected from 64 environments per seed and 64 updates
# after each vectorised step: the form of the study's SAC that a GPU runs in minutes.
defaults:
  - override /algo: sac
  - override /env: halfcheetah
  - override /solver: capped

preset: {name: tuned_sac_halfcheetah, algos: [sac]}
seeds: 5
total_steps: 1000000
algo:
  num_envs: 64
  updates_per_step: 64
  warmup_steps: 6400   # one logged iteration of uniform random actions (5,000 rounded up)
  log_every: 6400      # one metrics row per 100 vectorised steps
  eval_every: 26       # 6 evaluations over the 156 iterations, the last at the end
