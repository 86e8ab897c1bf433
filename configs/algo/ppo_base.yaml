# The study's base PPO: advantages = returns-to-go minus the value baseline, no GAE.
name: ppo_base
variant: base
total_steps: ${total_steps}
num_envs: 1              # environments per seed (the study stepped one)
rollout_steps: 2048      # steps per environment per iteration
num_epochs: 10
num_minibatches: 1       # full-batch updates
learning_rate: 3.0e-4
anneal_lr: false
gamma: 0.99
gae_lambda: 1.0          # unused by the base variant
clip_eps: 0.2
vf_coef: 0.5             # c1
ent_coef: 0.01           # c2
max_grad_norm: 0.0       # 0 disables global-norm clipping (the study names none)
normalize_advantages: true
learn_std: false         # fixed action std (study), or a learned state-independent log-std
init_std: 0.5
actor_hidden: [64, 64]
critic_hidden: [64, 64]
activation: relu
normalize_obs: false
normalize_reward: false  # rewards / running std of the discounted return (SB3 VecNormalize)
reward_scale: 1.0
eval_every: 10           # iterations between deterministic evaluations
eval_episodes: 5
