# @package _global_
# The study's PPO with GAE on HalfCheetah: its hyperparameters are algo=ppo's defaults (one environment,
# 2,048-step rollouts, 10 epochs of 32 minibatches, fixed std 0.5, 64-64 ReLU networks), 5 trials
# of 1M environment steps each.
defaults:
  - override /algo: ppo
  - override /env: halfcheetah

preset: {name: paper_ppo_halfcheetah, algos: [ppo]}
seeds: 5
total_steps: 1000000
