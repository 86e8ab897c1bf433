# @package _global_
# Massively parallel PPO on hopper: 2,048 environments per seed, 16-step rollouts, a learned std
# and observation normalisation (in the spirit of Brax's MJX PPO settings).
defaults:
  - override /algo: ppo
  - override /env: hopper
  - override /solver: capped

preset: {name: tuned_ppo_hopper, algos: [ppo]}
seeds: 5
total_steps: 14942208  # 456 iterations of 2,048 x 16 steps; the learning rate anneals over them
algo:
  num_envs: 2048
  rollout_steps: 16
  num_epochs: 4
  num_minibatches: 32
  learning_rate: 3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.001
  max_grad_norm: 1.0
  learn_std: true
  init_std: 1.0
  normalize_obs: true
  actor_hidden: [256, 256]
  critic_hidden: [256, 256, 256]
  activation: silu
  anneal_lr: true
  eval_every: 152  # three evaluations, the last at the end
  # 32 episodes per evaluation: this preset's policies occasionally collapse in an episode (1 of
  # 50 MJX episodes of its committed run), and one such episode in 8 moves a seed's mean
  # four times as much as one in 32
  eval_episodes: 32
