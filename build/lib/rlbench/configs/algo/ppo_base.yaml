# The study's base PPO: advantages are returns-to-go minus the value baseline (no GAE), and each
# epoch is one full-batch update (the study states neither minibatches nor their number).
defaults:
  - ppo
  - _self_

name: ppo_base
variant: base
num_minibatches: 1
