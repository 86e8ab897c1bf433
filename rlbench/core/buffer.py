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


def n_step_indices(buffer: ReplayBuffer, key: jax.Array, batch_size: int, n: int):
    """Where ``batch_size`` uniform n-step sequences lie: (rows [B, n], envs [B]). A sequence
    starts at any written row with n - 1 written rows after it (oldest first, across the
    wrap-around), so it never reads past the newest row or an unwritten one."""
    row_key, env_key = jax.random.split(key)
    starts = jax.random.randint(row_key, (batch_size,), 0, jnp.maximum(buffer.size - (n - 1), 1))
    oldest = (buffer.position - buffer.size) % buffer.rows
    rows = (oldest + starts[:, None] + jnp.arange(n)[None, :]) % buffer.rows
    envs = jax.random.randint(env_key, (batch_size,), 0, buffer.num_envs)
    return rows, envs


def n_step_batch(seq: dict, gamma: float) -> dict:
    """n consecutive transitions of one environment each -> one n-step transition each.

    seq: leaves [B, n, ...] with reward, terminated and ended (terminated or truncated) [B, n].
    The return sums gamma**k r_k while the episode lasts (through the step where it ends);
    next_obs and terminated are those of its last step, and discount = gamma**(steps summed),
    so the target is reward + discount (1 - terminated) V(next_obs). -> leaves [B, ...].
    """
    ended = seq["ended"].astype(jnp.float32)
    n = ended.shape[1]
    # step k counts while no earlier step of the sequence ended its episode
    alive = jnp.cumprod(jnp.concatenate([jnp.ones_like(ended[:, :1]), 1.0 - ended[:, :-1]], 1), 1)
    powers = gamma ** jnp.arange(n, dtype=jnp.float32)
    steps = alive.sum(axis=1).astype(jnp.int32)  # [B], 1..n
    last = jax.vmap(lambda x, i: x[i])
    return {
        "obs": seq["obs"][:, 0],
        "action": seq["action"][:, 0],
        "reward": jnp.sum(alive * powers * seq["reward"], axis=1),
        "next_obs": last(seq["next_obs"], steps - 1),
        "terminated": last(seq["terminated"], steps - 1),
        "discount": gamma ** steps.astype(jnp.float32),
    }


def sample_n_step(buffer: ReplayBuffer, key: jax.Array, batch_size: int, n: int, gamma: float):
    """Uniform sample of ``batch_size`` n-step transitions (``n_step_batch``), one gather."""
    rows, envs = n_step_indices(buffer, key, batch_size, n)
    seq = unpack(buffer.layout, buffer.storage[rows, envs[:, None]])
    return n_step_batch(seq, gamma)
