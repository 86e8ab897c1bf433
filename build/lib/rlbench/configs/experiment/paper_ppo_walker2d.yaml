# @package _global_
# The study's PPO with GAE (algo=ppo's defaults: one environment, 2,048-step rollouts, 10 epochs
# of 32 minibatches, fixed std 0.5, 64-64 ReLU) on Walker2d, which the study did not run: 5 trials of
# 1M environment steps, for the extended study.
defaults:
  - override /algo: ppo
  - override /env: walker2d

preset: {name: paper_ppo_walker2d, algos: [ppo]}
seeds: 5
total_steps: 1000000
