# @package _global_
# The study's SAC preset on Hopper: configs/algo/sac.yaml, 5 trials (the study managed 3),
# 1M environment steps per trial.
defaults:
  - override /algo: sac
  - override /env: hopper

seeds: 5
total_steps: 1000000
