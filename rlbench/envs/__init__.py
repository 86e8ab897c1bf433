"""Environments: Gymnasium-v4 Hopper and HalfCheetah on MJX, and Brax's ports for comparison.

The names below are plain data, so that checking a configuration imports neither JAX nor MuJoCo;
the environment classes are imported when first used.
"""

from __future__ import annotations

STUDY_ENVS = ("hopper", "halfcheetah")  # the study's two tasks
SUITE_ENVS = (*STUDY_ENVS, "walker2d", "ant")  # the locomotion suite public tables report
ENV_NAMES = (*SUITE_ENVS, "pointmass")  # pointmass: a tiny probe task for fast tests
MODELS = ("gymnasium", "brax")
RK4_STEPS = ("rolled", "mjx")  # env.rk4: rlbench's rolled RK4 step, or mjx.step's (unrolled)
GYMNASIUM_IDS = {
    "hopper": "Hopper-v4",
    "halfcheetah": "HalfCheetah-v4",
    "walker2d": "Walker2d-v4",
    "ant": "Ant-v4",
}

_LAZY = {
    "TimeStep": "rlbench.envs.wrappers",
    "TrainEnv": "rlbench.envs.wrappers",
    "INFO_KEYS": "rlbench.envs.locomotion",
    "MjxLocomotion": "rlbench.envs.locomotion",
    "BraxModelEnv": "rlbench.envs.locomotion",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'rlbench.envs' has no attribute {name!r}")


def make(
    name: str,
    model: str = "gymnasium",
    solver_iterations: int | None = None,
    ls_iterations: int | None = None,
    rk4: str = "rolled",
):
    """An unbatched environment by name (``ENV_NAMES``); model ``gymnasium`` or ``brax``;
    ``rk4`` one of ``RK4_STEPS``: how an RK4 body steps (``MjxLocomotion``)."""
    if name not in ENV_NAMES:
        raise ValueError(f"env.name must be one of {list(ENV_NAMES)}, got {name!r}")
    if model not in MODELS:
        raise ValueError(f"env.model must be one of {list(MODELS)}, got {model!r}")
    if name == "pointmass":
        from rlbench.envs.probe import PointMass

        return PointMass()
    from rlbench.envs import locomotion

    if model == "brax":
        return locomotion.BraxModelEnv(name)
    return locomotion.MjxLocomotion(locomotion.SPECS[name], solver_iterations, ls_iterations, rk4)


def from_config(env_cfg):
    """An ``EnvConfig`` -> its training environment (``TrainEnv``): the model, its solver settings
    (0 keeps the model file's), its RK4 step and the time limit."""
    from rlbench.envs.wrappers import TrainEnv

    return TrainEnv(
        make(
            env_cfg.name,
            env_cfg.model,
            env_cfg.solver_iterations or None,
            env_cfg.ls_iterations or None,
            env_cfg.rk4,
        ),
        env_cfg.episode_length,
    )


__all__ = [
    "ENV_NAMES",
    "STUDY_ENVS",
    "SUITE_ENVS",
    "GYMNASIUM_IDS",
    "INFO_KEYS",
    "MODELS",
    "RK4_STEPS",
    "MjxLocomotion",
    "BraxModelEnv",
    "TimeStep",
    "TrainEnv",
    "from_config",
    "make",
]
