# @package _global_
# An opt-in "modern SAC" on Hopper, beside the study's SAC (tuned_sac_hopper): the changes that
# recent SAC-family agents share, so a report can say how far the study's SAC is from what its
# family reaches at 1M steps. Layer-normalised critics (RLPD, Ball et al. 2023) keep Q bounded
# when it is updated more often; two gradient updates per environment step (128 after each
# vectorised step of 64 environments); 20 evaluation episodes per seed so a final mean is not one
# fall. Every other hyperparameter is the study's SAC. 10 seeds.
defaults:
  - override /algo: sac
  - override /env: hopper
  - override /solver: capped

preset: {name: modern_sac_hopper, algos: [sac]}
seeds: 10
total_steps: 1000000
algo:
  num_envs: 64
  updates_per_step: 128
  critic_layer_norm: true
  warmup_steps: 6400   # one logged iteration of uniform random actions (5,000 rounded up)
  log_every: 6400      # one metrics row per 100 vectorised steps
  eval_every: 26       # 6 evaluations over the 156 iterations, the last at the end
  eval_episodes: 20
