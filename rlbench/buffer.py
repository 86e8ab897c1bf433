"""A circular replay buffer as a pure pytree, one per seed (vmap adds the seed axis).

Storage is [rows, num_envs, ...]: each insert writes one row holding a transition of every
environment, so an insert is a single dynamic-update-slice, never a roll of the whole buffer.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from flax import struct


@struct.dataclass
class ReplayBuffer:
    data: dict  # name -> [rows, num_envs, ...]
    position: jax.Array  # [] int32, the next row to write
    size: jax.Array  # [] int32, rows written so far (at most rows)

    @property
    def rows(self) -> int:
        return jax.tree.leaves(self.data)[0].shape[0]

    @property
    def num_envs(self) -> int:
        return jax.tree.leaves(self.data)[0].shape[1]


def init_buffer(rows: int, example: dict) -> ReplayBuffer:
    """Empty buffer of ``rows`` rows shaped like ``example`` (leaves [num_envs, ...])."""
    data = jax.tree.map(lambda x: jnp.zeros((rows,) + x.shape, x.dtype), example)
    return ReplayBuffer(data, jnp.zeros((), jnp.int32), jnp.zeros((), jnp.int32))


def insert(buffer: ReplayBuffer, row: dict) -> ReplayBuffer:
    """Write one row (leaves [num_envs, ...]) at the write position, overwriting the oldest."""
    data = jax.tree.map(
        lambda store, x: jax.lax.dynamic_update_index_in_dim(store, x, buffer.position, 0),
        buffer.data,
        row,
    )
    return ReplayBuffer(
        data,
        (buffer.position + 1) % buffer.rows,
        jnp.minimum(buffer.size + 1, buffer.rows),
    )


def sample(buffer: ReplayBuffer, key: jax.Array, batch_size: int) -> dict:
    """Uniform sample, with replacement, of ``batch_size`` transitions among those written."""
    row_key, env_key = jax.random.split(key)
    rows = jax.random.randint(row_key, (batch_size,), 0, jnp.maximum(buffer.size, 1))
    envs = jax.random.randint(env_key, (batch_size,), 0, buffer.num_envs)
    return jax.tree.map(lambda store: store[rows, envs], buffer.data)


def bytes_per_seed(rows: int, example: dict) -> int:
    """Device bytes one seed's buffer takes (example leaves [num_envs, ...])."""
    return sum(rows * x.size * x.dtype.itemsize for x in jax.tree.leaves(example))
