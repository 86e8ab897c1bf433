"""rlbench's own algorithms, registered here as any package registers one of its own
(``rlbench.register``): each is a package holding its config record beside the module that
implements the protocol (``rlbench.training``: ``init``, ``update``, ``policy_of``, ``act_policy``,
``memory_bytes`` and ``first_learning_iteration``). The registry imports this package before
any plugin."""


def lazy(package: str, where: dict):
    """The ``__getattr__`` of an algorithm package: each name of ``where`` (name -> submodule)
    imported at first use, so that composing a configuration (which reads only the config
    record) does not import JAX and MJX. Defined before the registrations below, which import
    the packages."""

    def __getattr__(name: str):
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        import importlib
        import sys

        value = getattr(importlib.import_module(f"{package}.{where[name]}"), name)
        setattr(sys.modules[package], name, value)
        return value

    return __getattr__


from rlbench.algos.ppo.config import PPOConfig  # noqa: E402 - after lazy, which it uses
from rlbench.algos.sac.config import SACConfig  # noqa: E402
from rlbench.config.registry import register  # noqa: E402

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
