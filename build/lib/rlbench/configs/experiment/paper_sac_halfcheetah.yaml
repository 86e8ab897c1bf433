# @package _global_
# The study's SAC on HalfCheetah: its hyperparameters are algo=sac's defaults (lr 3e-4, gamma 0.99,
# tau 0.005, batch 256, 1M buffer, twin critics, automatic temperature, one update per step from
# one environment), 5 trials of 1M environment steps each.
defaults:
  - override /algo: sac
  - override /env: halfcheetah

preset: {name: paper_sac_halfcheetah, algos: [sac]}
seeds: 5
total_steps: 1000000
