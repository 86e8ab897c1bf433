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
# the dot algorithms a learner's gradient updates may use (jax.lax.DotAlgorithmPreset names):
# "process" keeps the run's matmul_precision; the ones after F32_F32_F32 use tensor cores and
# compile on GPUs only (X3, X6: that many passes of the rounded inputs, near float32's accuracy)
UPDATE_PRECISIONS = ("process", "F32_F32_F32", "TF32_TF32_F32_X3", "BF16_BF16_F32_X3")
UPDATE_PRECISIONS += ("BF16_BF16_F32_X6", "TF32_TF32_F32")
CPU_UPDATE_PRECISIONS = UPDATE_PRECISIONS[:2]
MAX_EPISODE_LENGTH = 1_000_000
# the configuration files: the package rlbench.configs (configs/ in a checkout), as hydra sees it
CONFIG_MODULE = "rlbench.configs"
CONFIG_PATH = "pkg://rlbench.configs"
