# @package _global_
# SAC for massively parallel simulation on HalfCheetah: still SAC (twin critics, tanh-Gaussian
# actor, automatic temperature), but fed the way a GPU simulator feeds PPO. 1,024 environments
# per seed and few, large updates: 4 updates of 4,096 after each vectorised step, an update-to-data
# ratio of 1/256 (the study's SAC makes one update of 256 per environment step). Samples are
# reused 16 times on average instead of 256, so each update must carry more: 3-step returns,
# layer-normalised critics (Q stays bounded with large batches; RLPD, Ball et al. 2023), wider
# critics. The recipe follows FastTD3 (Seo et al. 2025) in these choices; each is an option of
# algo=sac, and docs/methods.md says what each is measured to do. The other Walker2d, Hopper
# and Ant presets include this one and change only the environment.
defaults:
  - override /algo: sac
  - override /env: halfcheetah
  - override /solver: capped

preset: {name: fast_sac_halfcheetah, algos: [sac]}
seeds: 5
total_steps: 10240000   # 100 iterations of 100 vectorised steps of 1,024 environments
algo:
  num_envs: 1024
  batch_size: 4096
  updates_per_step: 4
  n_step: 3
  critic_layer_norm: true
  critic_hidden: [512, 512]
  buffer_size: 1024000  # 1,000 rows of 1,024 environments: the last ~10% of the run
  warmup_steps: 102400  # one logged iteration of uniform random actions
  log_every: 102400     # one metrics row per 100 vectorised steps
  eval_every: 10        # 10 evaluations, the last at the end
