# @package _global_
# Massively parallel PPO on halfcheetah: thousands of environments per seed, short rollouts, a learned
# std and observation normalisation (in the spirit of Brax's MJX PPO settings).
defaults:
  - override /algo: ppo
  - override /env: halfcheetah

seeds: 5
# 456 iterations of 2,048 x 16 steps, what every GPU run of this preset trained for (the learning
# rate anneals over them)
total_steps: 14942208
env:
  # the constraint solver capped at 4 Newton and 8 line-search iterations, as in every GPU run of
  # this preset (the model files leave MuJoCo's 100 and 50; README, "The constraint solver's
  # limits": 3.1x to 4.7x faster per step on an H100)
  solver_iterations: 4
  ls_iterations: 8
algo:
  num_envs: 2048
  rollout_steps: 16
  num_epochs: 4
  num_minibatches: 32
  learning_rate: 3.0e-4
  gamma: 0.95
  gae_lambda: 0.95
  ent_coef: 0.001
  max_grad_norm: 1.0
  learn_std: true
  # 0.135 since session 23 (before: 1.0). From 1.0 the GPU run measured 2,155 +- 65 at 14.9M steps
  # (runs_gpu_c_cap.txt, H100), every one of its 5 seeds flipped onto its back. From 0.135, on this
  # preset otherwise unchanged, five CPU trials ran forward: 5,447 at 4.36M steps
  # (runs/probe_ppo_hc_2048x16_std0.135_seed0_4.4m_cpu/), 4,817 at 4.98M (..._seed1_5.0m_cpu/),
  # 5,861 at 6.88M (..._seed2_6.9m_cpu/), then two more in one program 5,494 and 5,416 at 4.98M
  # (..._seed3x2_5.0m_cpu/); at 256 envs x 16 steps (1M) five trials gave 4,972 +- 505
  # against 1.0's 1,411 (flipped) and 603 (stationary). The 5 seeds x 14.9M on the GPU (call U,
  # runs_gpu_g_solo.txt) are not measured yet.
  init_std: 0.135
  normalize_obs: true
  actor_hidden: [256, 256]
  critic_hidden: [256, 256, 256]
  activation: silu
  anneal_lr: true
  eval_every: 152
  eval_episodes: 8
