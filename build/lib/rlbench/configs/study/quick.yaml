# The whole pipeline at tiny sizes (configs/experiment/quick.yaml: a few thousand steps, 2 seeds):
# PPO and SAC on HalfCheetah, trained, checked in Gymnasium, filmed and reported, in a few minutes
# on 2 CPU cores (the two runs at once: XLA compiles each program on one core). It shows that
# every part works, not what the algorithms learn.
seeds: 2
episodes: 2
video_steps: 100
per_device: 2
runs:
  ppo_halfcheetah: [experiment=quick, algo=ppo, env=halfcheetah]
  sac_halfcheetah: [experiment=quick, algo=sac, env=halfcheetah]
