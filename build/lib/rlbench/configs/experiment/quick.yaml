# @package _global_
# A smoke run of the whole pipeline (compile, train, evaluate, write every output) that finishes
# in a few minutes on a 2-core CPU. It checks that the pipeline works, not that the algorithm
# learns: 4,096 steps are a fraction of one HalfCheetah episode's worth of learning, so its
# returns stay near zero (about -1 to -300 for PPO, whose policy barely moves). Per-algorithm
# sizes are in configs/experiment_algo/quick_<algo>.yaml.
defaults:
  - override /env: halfcheetah

seeds: 2
chunk_iterations: 2
