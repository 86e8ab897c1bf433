# command: python -m rlbench.run experiment=fast_sac_hopper seeds=2 total_steps=3072000 algo.eval_every=3 algo.updates_per_step=32 hydra.run.dir=/tmp/drive3/updates_32
algo:
  name: sac
  total_steps: 3072000
  num_envs: 1024
  learning_rate: 0.0003
  alpha_learning_rate: null
  gamma: 0.99
  tau: 0.005
  batch_size: 4096
  buffer_size: 1024000
  warmup_steps: 102400
  updates_per_step: 32
  n_step: 3
  block_sampling: false
  update_unroll: 1
  actor_hidden:
  - 256
  - 256
  critic_hidden:
  - 512
  - 512
  critic_layer_norm: true
  activation: relu
  init_alpha: 1.0
  autotune_alpha: true
  target_entropy: null
  max_grad_norm: 0.0
  reward_scale: 1.0
  normalize_obs: false
  modified_reward: false
  log_every: 102400
  eval_every: 3
  eval_episodes: 5
env:
  name: hopper
  model: gymnasium
  episode_length: 1000
  solver_iterations: 4
  ls_iterations: 8
seeds: 2
seed: 0
chunk_iterations: 0
checkpoint_every: 1
out_dir: runs
devices: all
matmul_precision: highest
deterministic: false
