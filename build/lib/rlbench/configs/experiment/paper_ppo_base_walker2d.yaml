# @package _global_
# The study's base PPO (returns-to-go minus the value baseline, full-batch epochs;
# configs/algo/ppo_base.yaml) on Walker2d, which the study did not run: 5 trials of 1M steps.
defaults:
  - override /algo: ppo_base
  - override /env: walker2d

preset: {name: paper_ppo_base_walker2d, algos: [ppo_base]}
seeds: 5
total_steps: 1000000
