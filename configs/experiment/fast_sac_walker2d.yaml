# @package _global_
# fast_sac_halfcheetah's recipe (SAC for massively parallel simulation; every value and its
# reason is there) on Walker2d.
defaults:
  - fast_sac_halfcheetah
  - override /env: walker2d

preset: {name: fast_sac_walker2d, algos: [sac]}
