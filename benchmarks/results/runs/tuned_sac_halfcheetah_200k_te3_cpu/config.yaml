algo:
  name: sac
  total_steps: 204800
  num_envs: 128
  learning_rate: 0.0006
  gamma: 0.99
  tau: 0.005
  batch_size: 512
  buffer_size: 1048576
  warmup_steps: 12800
  updates_per_step: 16
  actor_hidden:
  - 256
  - 256
  critic_hidden:
  - 256
  - 256
  activation: relu
  init_alpha: 1.0
  autotune_alpha: true
  target_entropy: -3
  max_grad_norm: 0.0
  reward_scale: 1.0
  modified_reward: false
  log_every: 12800
  eval_every: 4
  eval_episodes: 8
env:
  name: halfcheetah
  model: gymnasium
  episode_length: 1000
  solver_iterations: 4
  ls_iterations: 8
seeds: 2
seed: 0
chunk_iterations: 0
checkpoint_every: 1
out_dir: /tmp/ab/te3
devices: all
