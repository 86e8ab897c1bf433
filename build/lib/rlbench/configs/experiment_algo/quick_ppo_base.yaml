# @package _global_
total_steps: 4096
algo:
  num_envs: 4
  rollout_steps: 128
  num_minibatches: 1
  num_epochs: 2
  eval_every: 4
  eval_episodes: 2
