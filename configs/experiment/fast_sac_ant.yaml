# @package _global_
# fast_sac_halfcheetah's recipe (SAC for massively parallel simulation; every value and its
# reason is there) on Ant.
defaults:
  - fast_sac_halfcheetah
  - override /env: ant

preset: {name: fast_sac_ant, algos: [sac]}
