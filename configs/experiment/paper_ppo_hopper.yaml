# @package _global_
# The study's ppo preset on hopper: its hyperparameters exactly (configs/algo/ppo.yaml),
# 5 trials, 1M environment steps per trial (= the study's 1000 episodes on HalfCheetah).
defaults:
  - override /algo: ppo
  - override /env: hopper

seeds: 5
total_steps: 1000000
