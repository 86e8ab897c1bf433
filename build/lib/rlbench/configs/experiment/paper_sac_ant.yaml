# @package _global_
# The study's SAC (algo=sac's defaults) on Ant, which the study did not run: 5 trials of 1M
# environment steps, for the extended study.
defaults:
  - override /algo: sac
  - override /env: ant

preset: {name: paper_sac_ant, algos: [sac]}
seeds: 5
total_steps: 1000000
