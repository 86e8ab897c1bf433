# command: python -m rlbench.run experiment=tuned_sac_hopper algo.num_envs=256 algo.updates_per_step=256
algo:
  name: sac
  total_steps: 1000000
  num_envs: 256
  learning_rate: 0.0003
  alpha_learning_rate: null
  gamma: 0.99
  tau: 0.005
  batch_size: 256
  buffer_size: 1000000
  warmup_steps: 6400
  updates_per_step: 256
  n_step: 1
  block_sampling: false
  update_unroll: 1
  shared_actor_pass: false
  update_precision: process
  actor_hidden:
  - 256
  - 256
  critic_hidden:
  - 256
  - 256
  critic_layer_norm: false
  activation: relu
  init_alpha: 1.0
  autotune_alpha: true
  target_entropy: null
  max_grad_norm: 0.0
  reward_scale: 1.0
  normalize_obs: false
  modified_reward: false
  log_every: 6400
  eval_every: 26
  eval_episodes: 5
env:
  name: hopper
  model: gymnasium
  episode_length: 1000
  solver_iterations: 4
  ls_iterations: 8
  rk4: rolled
seeds: 5
seed: 0
chunk_iterations: 0
checkpoint_every: 1
out_dir: runs
devices: all
matmul_precision: highest
deterministic: false
