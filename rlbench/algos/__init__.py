"""rlbench's own algorithms, registered here as any package registers one of its own
(``rlbench.register``): each is a package holding its config record beside the module that
implements the protocol (``rlbench.training``: ``init``, ``update``, ``policy_of``, ``act_policy``,
``memory_bytes`` and ``first_learning_iteration``). The registry imports this package before
any plugin."""

from rlbench.algos.ppo.config import PPOConfig
from rlbench.algos.sac.config import SACConfig
from rlbench.config.registry import register

register("ppo", PPOConfig, "rlbench.algos.ppo", fixed=(("variant", "gae"),), label="PPO (GAE)")
register(
    "ppo_base",
    PPOConfig,
    "rlbench.algos.ppo",
    fixed=(("variant", "base"),),
    schema="ppo",
    label="base PPO",
)
register("sac", SACConfig, "rlbench.algos.sac", label="SAC", sizes=("num_envs", "buffer_size"))


def module_for(algo: str):
    """The module implementing the algorithm named ``algo``, through the registry
    (``rlbench.config.algorithms()``, where ``rlbench.register`` adds algorithms from outside)."""
    from rlbench.config import algorithms

    return algorithms()[algo].load()
