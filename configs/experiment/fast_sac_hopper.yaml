# @package _global_
# fast_sac_halfcheetah's recipe (SAC for massively parallel simulation; every value and its
# reason is there) on Hopper, with 16 times the gradient updates per sample: 64 updates of 1,024
# after each vectorised step (each sample reused 64 times on average, against HalfCheetah's 16).
# Hopper's reward for staying healthy is learned only with that reuse; the initial temperature,
# target entropy, observation normalisation, buffer size and reward scale each moved it little
# (docs/methods.md, "Why Hopper needs more updates"). Each update is smaller and there are 16
# times as many, so the run is shorter: 30 iterations of 102,400 steps instead of 100.
defaults:
  - fast_sac_halfcheetah
  - override /env: hopper

preset: {name: fast_sac_hopper, algos: [sac]}
total_steps: 3072000   # 30 iterations of 100 vectorised steps of 1,024 environments
algo:
  batch_size: 1024
  updates_per_step: 64
  eval_every: 3        # 10 evaluations, the last at the end
