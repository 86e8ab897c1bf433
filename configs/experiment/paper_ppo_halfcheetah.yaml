# @package _global_
# The study's ppo preset on halfcheetah: its hyperparameters exactly (configs/algo/ppo.yaml),
# 5 trials, 1M environment steps per trial (= the study's 1000 episodes on HalfCheetah).
defaults:
  - override /algo: ppo
  - override /env: halfcheetah

seeds: 5
total_steps: 1000000
