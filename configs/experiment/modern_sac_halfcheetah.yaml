# @package _global_
# An opt-in "modern SAC" on HalfCheetah: the study's SAC (tuned_sac_halfcheetah, included below, so every
# hyperparameter not named here is the study's) with the changes that recent SAC-family agents
# share, so a report can say how far the study's SAC is from what its family reaches at 1M steps.
# Layer-normalised critics (RLPD, Ball et al. 2023) keep Q bounded when it is updated more often;
# two gradient updates per environment step (128 after each vectorised step of 64 environments);
# 20 evaluation episodes per seed so a final mean is not one fall. 10 seeds.
defaults:
  - tuned_sac_halfcheetah

preset: {name: modern_sac_halfcheetah, algos: [sac]}
seeds: 10
algo:
  updates_per_step: 128
  critic_layer_norm: true
  eval_episodes: 20
