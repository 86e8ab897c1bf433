# The whole pipeline at tiny sizes (configs/experiment/quick.yaml: a few thousand steps, 2 seeds):
# PPO and SAC on both environments, trained, checked in Gymnasium, filmed and reported, on 2 CPU
# cores in minutes. It shows that every part works, not what the algorithms learn.
seeds: 2
episodes: 2
video_steps: 100
runs:
  ppo_hopper: [experiment=quick, algo=ppo, env=hopper]
  ppo_halfcheetah: [experiment=quick, algo=ppo, env=halfcheetah]
  sac_hopper: [experiment=quick, algo=sac, env=hopper]
  sac_halfcheetah: [experiment=quick, algo=sac, env=halfcheetah]
