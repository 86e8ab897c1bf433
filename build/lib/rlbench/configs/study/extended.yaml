# The study's PPO with GAE and SAC on the whole locomotion suite public tables report: Hopper,
# HalfCheetah, Walker2d and Ant, in the forms a GPU runs in minutes (as study=paper: PPO from 256
# environments x 8 steps, SAC with one update per environment step from 64 environments; the
# constraint solver capped), 10 seeds x 1M steps each.
seeds: 10
episodes: 10
video_steps: null
runs:
  ppo_hopper: [experiment=paper_ppo_hopper, algo.num_envs=256, algo.rollout_steps=8, algo.eval_every=61, solver=capped]
  ppo_halfcheetah: [experiment=paper_ppo_halfcheetah, algo.num_envs=256, algo.rollout_steps=8, algo.eval_every=61, solver=capped]
  ppo_walker2d: [experiment=paper_ppo_walker2d, algo.num_envs=256, algo.rollout_steps=8, algo.eval_every=61, solver=capped]
  ppo_ant: [experiment=paper_ppo_ant, algo.num_envs=256, algo.rollout_steps=8, algo.eval_every=61, solver=capped]
  sac_hopper: [experiment=tuned_sac_hopper]
  sac_halfcheetah: [experiment=tuned_sac_halfcheetah]
  sac_walker2d: [experiment=tuned_sac_walker2d]
  sac_ant: [experiment=tuned_sac_ant]
