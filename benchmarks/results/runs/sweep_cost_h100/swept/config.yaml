# command: python -m rlbench.run experiment=tuned_sac_halfcheetah seeds=10 total_steps=32000 algo.eval_every=5 sweep.algo.learning_rate=[1e-4,2e-4,3e-4,6e-4,1e-3] hydra.run.dir=/tmp/drive_sweep_cost/swept
algo:
  name: sac
  total_steps: 32000
  num_envs: 64
  learning_rate: 0.0003
  alpha_learning_rate: null
  gamma: 0.99
  tau: 0.005
  batch_size: 256
  buffer_size: 1000000
  warmup_steps: 6400
  updates_per_step: 64
  n_step: 1
  block_sampling: false
  update_unroll: 1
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
  eval_every: 5
  eval_episodes: 5
env:
  name: halfcheetah
  model: gymnasium
  episode_length: 1000
  solver_iterations: 4
  ls_iterations: 8
seeds: 10
seed: 0
chunk_iterations: 0
checkpoint_every: 1
out_dir: runs
devices: all
matmul_precision: highest
deterministic: false
sweep:
  algo:
    learning_rate:
    - 0.0001
    - 0.0002
    - 0.0003
    - 0.0006
    - 0.001
