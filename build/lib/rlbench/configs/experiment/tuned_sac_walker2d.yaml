# @package _global_
# The study's SAC hyperparameters on Walker2d with the samples collected from 64 environments per
# seed and 64 updates after each vectorised step (one update per environment step, as in the
# study), the form a GPU runs in minutes (as tuned_sac_hopper).
defaults:
  - override /algo: sac
  - override /env: walker2d
  - override /solver: capped

preset: {name: tuned_sac_walker2d, algos: [sac]}
seeds: 5
total_steps: 1000000
algo:
  num_envs: 64
  updates_per_step: 64
  warmup_steps: 6400   # one logged iteration of uniform random actions (5,000 rounded up)
  log_every: 6400      # one metrics row per 100 vectorised steps
  eval_every: 26       # 6 evaluations over the 156 iterations, the last at the end
