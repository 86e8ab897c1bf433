"""Typed, frozen configuration records and their checks, the registry of algorithms,
hyperparameter sweeps, and hydra's shell (``rlbench.config.hydra``). The records are the one
source of defaults. This package's names are rlbench's configuration API: an algorithm of one's
own declares its record's fields with ``option``, checks them with ``require``, and registers
with ``register``; ``algorithms()`` is the registry with every registration loaded."""

from rlbench.config.build import build_configs, config_dict
from rlbench.config.checks import ConfigError, require
from rlbench.config.fields import ACTIVATION_NAMES, MATMUL_PRECISIONS, MAX_EPISODE_LENGTH, option
from rlbench.config.records import RUN_KEYS, EnvConfig, OffPolicySchedule, RunConfig
from rlbench.config.registry import (
    ALGORITHMS,
    PLUGIN_ENV,
    PLUGIN_GROUP,
    Algorithm,
    algo_names,
    algorithms,
    load_plugins,
    register,
)
from rlbench.config.sweeps import Sweep, build_sweep

__all__ = [
    "ACTIVATION_NAMES",
    "ALGORITHMS",
    "MATMUL_PRECISIONS",
    "MAX_EPISODE_LENGTH",
    "PLUGIN_ENV",
    "PLUGIN_GROUP",
    "RUN_KEYS",
    "Algorithm",
    "ConfigError",
    "EnvConfig",
    "OffPolicySchedule",
    "RunConfig",
    "Sweep",
    "algo_names",
    "algorithms",
    "build_configs",
    "build_sweep",
    "config_dict",
    "load_plugins",
    "option",
    "register",
    "require",
]
