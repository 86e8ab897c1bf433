algo:
  name: ppo
  variant: gae
  total_steps: 999936
  num_envs: 1
  rollout_steps: 512
  num_epochs: 20
  num_minibatches: 8
  learning_rate: 2.0633e-05
  anneal_lr: false
  gamma: 0.98
  gae_lambda: 0.92
  clip_eps: 0.1
  vf_coef: 0.58096
  ent_coef: 0.000401762
  max_grad_norm: 0.8
  normalize_advantages: true
  learn_std: true
  init_std: 0.1353352832366127
  actor_hidden:
  - 256
  - 256
  critic_hidden:
  - 256
  - 256
  activation: relu
  normalize_obs: true
  normalize_reward: true
  reward_scale: 1.0
  eval_every: 217
  eval_episodes: 5
env:
  name: halfcheetah
  model: gymnasium
  episode_length: 1000
  solver_iterations: 0
  ls_iterations: 0
seeds: 5
seed: 0
chunk_iterations: 0
checkpoint_every: 1
out_dir: runs
devices: all
