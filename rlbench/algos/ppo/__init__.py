"""PPO, both of the study's variants (GAE, and base: returns-to-go minus the value baseline), as
pure functions of one state record: the algorithm module the registry names (its protocol is
``rlbench.training``'s). ``config`` holds its record, ``parts`` its state and fixed parts, ``ppo``
the rollout, the loss and the update."""

# each name and the submodule it lives in: imported at first use, so that composing a
# configuration (which imports only ``config``) does not import JAX and MJX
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


def __getattr__(name: str):
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
    globals()[name] = value
    return value
