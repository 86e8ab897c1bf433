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
  # 1.0 is what the GPU rows measured (2,155 +- 65 at 14.9M steps, every seed flipped onto its
  # back). The CPU probe of sessions 15 and 16 at 256 envs x 16 steps (1M steps) ran forward from
  # 0.135 (five trials, 4,972 +- 505) and not from 1.0 (1,411 flipped, 603 stationary): call U
  # (benchmarks/runs_gpu_g_solo.txt) tests 0.135 at this size before the preset changes. Session
  # 18 ran this preset from 0.135 on the CPU for 4.36M of its steps, one seed: 5,447, forward
  # (runs/probe_ppo_hc_2048x16_std0.135_seed0_4.4m_cpu/); session 19 a second seed to 4.98M:
  # 4,817, forward (..._seed1_5.0m_cpu/); session 21 a third to 3.15M: 4,684, forward
  # (..._seed2_3.1m_cpu/), which session 22 resumed to 6.88M: 5,861, forward
  # (..._seed2_6.9m_cpu/); call U's 5 seeds decide.
  init_std: 1.0
  normalize_obs: true
  actor_hidden: [256, 256]
  critic_hidden: [256, 256, 256]
  activation: silu
  anneal_lr: true
  eval_every: 152
  eval_episodes: 8
