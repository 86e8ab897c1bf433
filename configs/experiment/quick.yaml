# @package _global_
# A smoke run that finishes in a few minutes on a 2-core CPU and still writes every output.
# Per-algorithm sizes live in configs/experiment_algo/quick_<algo>.yaml.
defaults:
  - override /env: halfcheetah

seeds: 2
chunk_iterations: 2
