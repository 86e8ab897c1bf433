# The study's cost question with modern answers: massively parallel PPO (2,048 environments per
# seed, 14.9M steps), the study's SAC from 64 environments per seed, and SAC for massively
# parallel simulation (fast_sac: 1,024 environments, few large updates, 10.2M steps), on both
# environments, 5 seeds each; the report's curves put all three against wall-clock.
seeds: 5
episodes: 10
video_steps: null
robustness: true  # each run's final policies on perturbed bodies (rlbench.robustness)
runs:
  ppo_hopper: [experiment=tuned_ppo_hopper]
  ppo_halfcheetah: [experiment=tuned_ppo_halfcheetah]
  sac_hopper: [experiment=tuned_sac_hopper]
  sac_halfcheetah: [experiment=tuned_sac_halfcheetah]
  fast_sac_hopper: [experiment=fast_sac_hopper]
  fast_sac_halfcheetah: [experiment=fast_sac_halfcheetah]
