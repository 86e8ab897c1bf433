# Walker2d and Ant, the two bodies public suites report beside Hopper and HalfCheetah: the tuned
# PPO presets and the study's SAC from 64 environments per seed, 5 seeds each, every run checked
# in Gymnasium's own Walker2d-v4 and Ant-v4 and filmed.
seeds: 5
episodes: 10
video_steps: null
robustness: true  # each run's final policies on perturbed bodies (rlbench.robustness)
runs:
  ppo_walker2d: [experiment=tuned_ppo_walker2d]
  ppo_ant: [experiment=tuned_ppo_ant]
  sac_walker2d: [experiment=tuned_sac_walker2d]
  sac_ant: [experiment=tuned_sac_ant]
