# The tuned presets: massively parallel PPO (2,048 environments per seed, 14.9M steps) and the
# study's SAC from 64 environments per seed, on both environments, 5 seeds each.
seeds: 5
episodes: 10
video_steps: null
runs:
  ppo_hopper: [experiment=tuned_ppo_hopper]
  ppo_halfcheetah: [experiment=tuned_ppo_halfcheetah]
  sac_hopper: [experiment=tuned_sac_hopper]
  sac_halfcheetah: [experiment=tuned_sac_halfcheetah]
