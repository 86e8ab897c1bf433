"""Running mean and variance of observations (parallel Welford), as a pytree carried in a state."""

from __future__ import annotations

import jax
import jax.numpy as jnp
from flax import struct


@struct.dataclass
class RunningStats:
    """mean, var: [D]; count: [] (float, so it never overflows in a long run)."""

    mean: jax.Array
    var: jax.Array
    count: jax.Array


def init_stats(size: int) -> RunningStats:
    return RunningStats(jnp.zeros(size), jnp.ones(size), jnp.asarray(1e-4))


def update_stats(stats: RunningStats, batch: jax.Array) -> RunningStats:
    """Fold a batch [N, D] into the statistics (Chan et al.'s pairwise combination)."""
    b_mean, b_var, b_count = batch.mean(0), batch.var(0), batch.shape[0]
    delta = b_mean - stats.mean
    total = stats.count + b_count
    mean = stats.mean + delta * b_count / total
    m2 = (
        stats.var * stats.count
        + b_var * b_count
        + jnp.square(delta) * stats.count * b_count / total
    )
    return RunningStats(mean, m2 / total, total)


def apply_stats(stats: RunningStats | None, x: jax.Array, clip: float = 10.0) -> jax.Array:
    """x [..., D] standardised by the running statistics and clipped; identity when stats is None."""
    if stats is None:
        return x
    return jnp.clip((x - stats.mean) / jnp.sqrt(stats.var + 1e-8), -clip, clip)
