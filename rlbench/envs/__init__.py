"""Environments: Gymnasium-v4 Hopper and HalfCheetah on MJX, and Brax's ports for comparison."""

from __future__ import annotations

from rlbench.envs.locomotion import (
    HALFCHEETAH_V4,
    HOPPER_V4,
    INFO_KEYS,
    BraxModelEnv,
    MjxLocomotion,
)
from rlbench.envs.wrappers import TimeStep, TrainEnv

STUDY_ENVS = ("hopper", "halfcheetah")
ENV_NAMES = (*STUDY_ENVS, "pointmass")  # pointmass: a tiny probe task for fast tests
MODELS = ("gymnasium", "brax")
GYMNASIUM_IDS = {"hopper": "Hopper-v4", "halfcheetah": "HalfCheetah-v4"}
_SPECS = {"hopper": HOPPER_V4, "halfcheetah": HALFCHEETAH_V4}


def make(
    name: str,
    model: str = "gymnasium",
    solver_iterations: int | None = None,
    ls_iterations: int | None = None,
):
    """An unbatched environment by name: ``hopper`` or ``halfcheetah``; model ``gymnasium`` or ``brax``."""
    if name not in ENV_NAMES:
        raise ValueError(f"env.name must be one of {list(ENV_NAMES)}, got {name!r}")
    if model not in MODELS:
        raise ValueError(f"env.model must be one of {list(MODELS)}, got {model!r}")
    if name == "pointmass":
        from rlbench.envs.probe import PointMass

        return PointMass()
    if model == "brax":
        return BraxModelEnv(name)
    return MjxLocomotion(_SPECS[name], solver_iterations, ls_iterations)


def from_config(env_cfg) -> TrainEnv:
    """An ``EnvConfig`` -> its training environment: the model, its solver settings (0 keeps the
    model file's) and the time limit."""
    return TrainEnv(
        make(
            env_cfg.name,
            env_cfg.model,
            env_cfg.solver_iterations or None,
            env_cfg.ls_iterations or None,
        ),
        env_cfg.episode_length,
    )


__all__ = [
    "ENV_NAMES",
    "STUDY_ENVS",
    "GYMNASIUM_IDS",
    "INFO_KEYS",
    "MODELS",
    "MjxLocomotion",
    "BraxModelEnv",
    "TimeStep",
    "TrainEnv",
    "from_config",
    "make",
]
