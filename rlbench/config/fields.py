"""How a config record declares a field (``option``: its default and its help line) and the
names several records allow."""

from __future__ import annotations

from dataclasses import field


def option(default, help: str):
    """A config field with its default and the one line ``--help`` prints beside it (the
    field's ``metadata["help"]``); for a record of a user's own algorithm too."""
    return field(default=default, metadata={"help": help})


ACTIVATION_NAMES = ("relu", "tanh", "elu", "silu")
MATMUL_PRECISIONS = ("highest", "high", "default")
MAX_EPISODE_LENGTH = 1_000_000
# the configuration files: the package rlbench.configs (configs/ in a checkout), as hydra sees it
CONFIG_MODULE = "rlbench.configs"
CONFIG_PATH = "pkg://rlbench.configs"
