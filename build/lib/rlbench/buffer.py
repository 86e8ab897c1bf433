"""A circular replay buffer as a pure pytree, one per seed (vmap adds the seed axis).

Storage is one float32 array [rows, num_envs, width]: a row holds a transition of every
environment, its fields packed side by side (``layout`` says where). An insert is a single
dynamic-update-slice and a sample a single gather, never a roll of the whole buffer. One array
rather than one per field also matters for speed: with five arrays, XLA copied some of them
whole on every environment step of the study's SAC preset (1M rows), which tripled its cost.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
from flax import struct

# (name, first column, shape of one environment's value, dtype)
Field = tuple[str, int, tuple[int, ...], str]


@struct.dataclass
class ReplayBuffer:
    storage: jax.Array  # [rows, num_envs, width] float32
    position: jax.Array  # [] int32, the next row to write
    size: jax.Array  # [] int32, rows written so far (at most rows)
    layout: tuple[Field, ...] = struct.field(pytree_node=False)

    @property
    def rows(self) -> int:
        return self.storage.shape[-3]

    @property
    def num_envs(self) -> int:
        return self.storage.shape[-2]

    @property
    def data(self) -> dict:
        """name -> [rows, num_envs, ...]: every stored field, unpacked (for inspection)."""
        return unpack(self.layout, self.storage)


def _layout(example: dict) -> tuple[Field, ...]:
    fields, start = [], 0
    for name in sorted(example):
        x = example[name]
        shape = tuple(x.shape[1:])
        fields.append((name, start, shape, jnp.dtype(x.dtype).name))
        start += math.prod(shape)
    return tuple(fields)


def _width(layout: tuple[Field, ...]) -> int:
    _, start, shape, _ = layout[-1]
    return start + math.prod(shape)


def pack(row: dict) -> jax.Array:
    """{name: [num_envs, *shape]} -> [num_envs, width] float32, fields in name order. Integer
    fields round-trip exactly while |x| < 2**24 (transitions hold flags and small counts)."""
    lead = jax.tree.leaves(row)[0].shape[:1]
    return jnp.concatenate(
        [row[k].reshape(lead + (-1,)).astype(jnp.float32) for k in sorted(row)], axis=-1
    )


def unpack(layout: tuple[Field, ...], packed: jax.Array) -> dict:
    """[..., width] -> {name: [..., *shape]} in each field's own dtype."""
    lead = packed.shape[:-1]
    return {
        name: packed[..., start : start + math.prod(shape)].reshape(lead + shape).astype(dtype)
        for name, start, shape, dtype in layout
    }


def init_buffer(rows: int, example: dict) -> ReplayBuffer:
    """Empty buffer of ``rows`` rows shaped like ``example`` (leaves [num_envs, ...])."""
    layout = _layout(example)
    num_envs = jax.tree.leaves(example)[0].shape[0]
    storage = jnp.zeros((rows, num_envs, _width(layout)), jnp.float32)
    return ReplayBuffer(storage, jnp.zeros((), jnp.int32), jnp.zeros((), jnp.int32), layout)


def insert(buffer: ReplayBuffer, row: dict) -> ReplayBuffer:
    """Write one row (leaves [num_envs, ...]) at the write position, overwriting the oldest."""
    storage = jax.lax.dynamic_update_index_in_dim(buffer.storage, pack(row), buffer.position, 0)
    return buffer.replace(
        storage=storage,
        position=(buffer.position + 1) % buffer.rows,
        size=jnp.minimum(buffer.size + 1, buffer.rows),
    )


def sample(buffer: ReplayBuffer, key: jax.Array, batch_size: int) -> dict:
    """Uniform sample, with replacement, of ``batch_size`` transitions among those written."""
    row_key, env_key = jax.random.split(key)
    rows = jax.random.randint(row_key, (batch_size,), 0, jnp.maximum(buffer.size, 1))
    envs = jax.random.randint(env_key, (batch_size,), 0, buffer.num_envs)
    return unpack(buffer.layout, buffer.storage[rows, envs])
