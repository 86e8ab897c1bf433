# @package _global_
# The study's base PPO on Hopper: returns-to-go minus the value baseline, full-batch epochs
# (configs/algo/ppo_base.yaml), otherwise algo=ppo's study values; 5 trials of 1M steps.
defaults:
  - override /algo: ppo_base
  - override /env: hopper

preset: {name: paper_ppo_base_hopper, algos: [ppo_base]}
seeds: 5
total_steps: 1000000
