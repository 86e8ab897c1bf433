algo:
  name: sac
  total_steps: 400000
  num_envs: 1
  learning_rate: 0.0003
  gamma: 0.99
  tau: 0.005
  batch_size: 256
  buffer_size: 400000
  warmup_steps: 5000
  updates_per_step: 1
  actor_hidden:
  - 256
  - 256
  critic_hidden:
  - 256
  - 256
  activation: relu
  init_alpha: 1.0
  autotune_alpha: true
  target_entropy: 0.0
  max_grad_norm: 0.0
  reward_scale: 1.0
  modified_reward: false
  log_every: 1000
  eval_every: 10
  eval_episodes: 5
env:
  name: hopper
  model: gymnasium
  episode_length: 1000
  solver_iterations: 0
  ls_iterations: 0
seeds: 2
seed: 0
chunk_iterations: 0
checkpoint_every: 1
out_dir: /work/runs_wip
devices: all
