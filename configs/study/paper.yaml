# The study's own configurations, PPO with GAE, base PPO and SAC on both environments, with
# every hyperparameter it states, in the parallel forms a GPU runs in minutes: PPO collects its
# 2,048 samples per update from 256 environments x 8 steps, base PPO from 64 x 32, and SAC keeps
# one gradient update per environment step with 64 environments and 64 updates per vectorised
# step; the constraint solver is capped (configs/solver/capped.yaml). 10 seeds where the study had
# 5 trials, 1M environment steps each. docs/results.md sets these beside the one-environment forms.
seeds: 10
episodes: 10      # Gymnasium check: episodes per seed
video_steps: null # rendered steps per seed (null: the whole episode)
robustness: true  # every run's final policies on perturbed bodies too (rlbench.robustness)
runs:
  ppo_hopper: [experiment=paper_ppo_hopper, algo.num_envs=256, algo.rollout_steps=8, algo.eval_every=61, solver=capped]
  ppo_halfcheetah: [experiment=paper_ppo_halfcheetah, algo.num_envs=256, algo.rollout_steps=8, algo.eval_every=61, solver=capped]
  ppo_base_hopper: [experiment=paper_ppo_base_hopper, algo.num_envs=64, algo.rollout_steps=32, algo.eval_every=61, solver=capped]
  ppo_base_halfcheetah: [experiment=paper_ppo_base_halfcheetah, algo.num_envs=64, algo.rollout_steps=32, algo.eval_every=61, solver=capped]
  sac_hopper: [experiment=tuned_sac_hopper]
  sac_halfcheetah: [experiment=tuned_sac_halfcheetah]
