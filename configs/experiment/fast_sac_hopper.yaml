# @package _global_
# fast_sac_halfcheetah's recipe (SAC for massively parallel simulation; every value and its
# reason is there) on Hopper.
defaults:
  - fast_sac_halfcheetah
  - override /env: hopper

preset: {name: fast_sac_hopper, algos: [sac]}
