"""PPO, both of the study's variants (GAE, and base: returns-to-go minus the value baseline), as
pure functions of one state record: the algorithm module the registry names (its protocol is
``rlbench.training``'s). ``config`` holds its record, ``parts`` its state and fixed parts, ``ppo``
the rollout, the loss and the update."""

from rlbench.algos import lazy

# each name and the submodule it lives in, imported at first use (``rlbench.algos.lazy``)
_WHERE = {
    "PPOConfig": "config",
    "PPOSpec": "parts",
    "PPOState": "parts",
    "Transition": "parts",
    "act_policy": "ppo",
    "advantages_and_targets": "ppo",
    "batch_advantages": "ppo",
    "bootstrap_values": "ppo",
    "first_learning_iteration": "ppo",
    "flat_batch": "ppo",
    "gaussian_entropy": "parts",
    "gaussian_log_prob": "parts",
    "init": "ppo",
    "input_stats": "ppo",
    "learn": "ppo",
    "learning_rate_schedule": "parts",
    "loss": "ppo",
    "memory_bytes": "ppo",
    "networks": "parts",
    "normalize_reward": "ppo",
    "optimizer": "parts",
    "policy_of": "ppo",
    "rollout": "ppo",
    "spec": "parts",
    "stagger": "ppo",
    "update": "ppo",
}
__all__ = sorted(_WHERE)
__getattr__ = lazy(__name__, _WHERE)
