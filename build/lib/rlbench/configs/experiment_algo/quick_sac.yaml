# @package _global_
total_steps: 4000
algo:
  num_envs: 4
  batch_size: 64
  buffer_size: 10000
  warmup_steps: 1000
  log_every: 500
  actor_hidden: [64, 64]
  critic_hidden: [64, 64]
  eval_every: 4
  eval_episodes: 2
