# command: python -m rlbench.run experiment=paper_ppo_hopper algo.num_envs=256 algo.rollout_steps=8 algo.eval_every=61 solver=capped algo.stagger_starts=true hydra.run.dir=/tmp/w2/shape_256x8_capped_staggered
algo:
  name: ppo
  variant: gae
  total_steps: 1000000
  num_envs: 256
  rollout_steps: 8
  num_epochs: 10
  num_minibatches: 32
  learning_rate: 0.0003
  anneal_lr: false
  gamma: 0.99
  gae_lambda: 0.95
  clip_eps: 0.2
  vf_coef: 0.5
  ent_coef: 0.01
  max_grad_norm: 0.0
  normalize_advantages: true
  advantage_norm_over: minibatch
  stagger_starts: true
  learn_std: false
  init_std: 0.5
  actor_hidden:
  - 64
  - 64
  critic_hidden:
  - 64
  - 64
  activation: relu
  normalize_obs: false
  normalize_reward: false
  reward_scale: 1.0
  eval_every: 61
  eval_episodes: 5
env:
  name: hopper
  model: gymnasium
  episode_length: 1000
  solver_iterations: 4
  ls_iterations: 8
seeds: 5
seed: 0
chunk_iterations: 0
checkpoint_every: 1
out_dir: runs
devices: all
matmul_precision: highest
deterministic: false
