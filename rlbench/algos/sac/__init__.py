"""SAC with twin critics, Polyak-averaged target critics and automatic temperature: the algorithm
module the registry names (its protocol is ``rlbench.training``'s). ``config`` holds its record,
``learner`` the losses and gradient steps, ``sac`` the environment steps, the replay buffer and
the update."""

from rlbench.algos import lazy

# each name and the submodule it lives in, imported at first use (``rlbench.algos.lazy``)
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
__getattr__ = lazy(__name__, _WHERE)
