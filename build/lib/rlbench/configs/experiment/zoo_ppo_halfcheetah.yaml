# @package _global_
# PPO on halfcheetah with the RL Baselines3 Zoo's published HalfCheetah hyperparameters (its
# hyperparams/ppo.yml, which report 5,819 at 1M steps): one environment,
# 512-step rollouts, 20 epochs of minibatches of 64, lr 2.0633e-5 (constant), gamma 0.98, GAE
# lambda 0.92, clip 0.1, value coefficient 0.58096, entropy 0.000401762, gradient norm 0.8, a
# learned state-independent log-std starting at -2 (std 0.135), 256-256 ReLU networks, and
# VecNormalize (observations and rewards); advantages normalised per minibatch, as SB3 does. Not
# matched: SB3's network initialisation (ortho_init=False there: PyTorch's default layers).
defaults:
  - override /algo: ppo
  - override /env: halfcheetah

preset: {name: zoo_ppo_halfcheetah, algos: [ppo]}
seeds: 5
total_steps: 999936  # 1,953 iterations of 512 steps
algo:
  num_envs: 1
  rollout_steps: 512
  num_minibatches: 8
  num_epochs: 20
  learning_rate: 2.0633e-5
  anneal_lr: false
  gamma: 0.98
  gae_lambda: 0.92
  clip_eps: 0.1
  vf_coef: 0.58096
  ent_coef: 0.000401762
  max_grad_norm: 0.8
  learn_std: true
  init_std: 0.1353352832366127  # exp(-2)
  actor_hidden: [256, 256]
  critic_hidden: [256, 256]
  activation: relu
  normalize_obs: true
  normalize_reward: true
  eval_every: 217  # 9 evaluations, the last at the end
  eval_episodes: 5
