# SAC with twin critics, target networks and automatic temperature. Study values unless noted.
name: sac
total_steps: ${total_steps}
num_envs: 1              # environments per seed (the study stepped one)
learning_rate: 3.0e-4
alpha_learning_rate: 0.0 # the temperature's own step size (Brax's SAC: 3e-4); 0 = learning_rate
gamma: 0.99
tau: 0.005
batch_size: 256
buffer_size: 1000000     # transitions per seed
warmup_steps: 5000       # uniform random actions first (not stated by the study; CleanRL uses 5000)
updates_per_step: 1      # gradient updates per vectorised environment step
actor_hidden: [256, 256] # not stated by the study; the usual SAC width
critic_hidden: [256, 256]
activation: relu
init_alpha: 1.0
autotune_alpha: true
target_entropy: 0.0      # 0 = minus the action dimension
max_grad_norm: 0.0
reward_scale: 1.0
modified_reward: false   # the study's shaping: +1 if torso z >= 0, else -2
log_every: 1000          # environment steps per seed per logged iteration
eval_every: 10           # iterations between deterministic evaluations
eval_episodes: 5
