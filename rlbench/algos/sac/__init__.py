"""SAC with twin critics, Polyak-averaged target critics and automatic temperature: the algorithm
module the registry names (its protocol is ``rlbench.training``'s). ``config`` holds its record,
``learner`` the losses and gradient steps, ``sac`` the environment steps, the replay buffer and
the update."""

# each name and the submodule it lives in: imported at first use, so that composing a
# configuration (which imports only ``config``) does not import JAX and MJX
_WHERE = {
    "Noise": "learner",
    "SACConfig": "config",
    "SACLearner": "learner",
    "SACSpec": "learner",
    "SACState": "sac",
    "act_policy": "sac",
    "block_update": "sac",
    "draw": "sac",
    "draw_block": "sac",
    "env_step": "sac",
    "first_learning_iteration": "sac",
    "gradient_update": "sac",
    "init": "sac",
    "keep_if": "sac",
    "learn": "learner",
    "memory_bytes": "sac",
    "policy_of": "sac",
    "sample_action": "learner",
    "shaped_reward": "sac",
    "spec": "learner",
    "standardized": "sac",
    "transition_row": "sac",
    "update": "sac",
    "updates": "sac",
}
__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
    globals()[name] = value
    return value
