# command: python -m rlbench.run experiment=tuned_ppo_walker2d hydra.run.dir=/tmp/w1/walker2d_ppo
algo:
  name: ppo
  variant: gae
  total_steps: 14942208
  num_envs: 2048
  rollout_steps: 16
  num_epochs: 4
  num_minibatches: 32
  learning_rate: 0.0003
  anneal_lr: true
  gamma: 0.99
  gae_lambda: 0.95
  clip_eps: 0.2
  vf_coef: 0.5
  ent_coef: 0.001
  max_grad_norm: 1.0
  normalize_advantages: true
  advantage_norm_over: minibatch
  stagger_starts: false
  learn_std: true
  init_std: 1.0
  actor_hidden:
  - 256
  - 256
  critic_hidden:
  - 256
  - 256
  - 256
  activation: silu
  normalize_obs: true
  normalize_reward: false
  reward_scale: 1.0
  eval_every: 152
  eval_episodes: 32
env:
  name: walker2d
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
