# @package _global_
# The study's SAC preset on HalfCheetah: configs/algo/sac.yaml, 5 trials (the study managed 1),
# 1M environment steps per trial.
defaults:
  - override /algo: sac
  - override /env: halfcheetah

seeds: 5
total_steps: 1000000
