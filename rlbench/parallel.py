"""The one place where seeds become a batch axis.

``over_seeds(fn)`` turns a one-seed function into a seed-batched one; everything else in rlbench is
written for a single seed. Keys are raw uint32 keys so that a whole batched state checkpoints as
plain arrays.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp


def seed_keys(seed: int, num_seeds: int) -> jax.Array:
    """[num_seeds, 2] uint32 keys; trial i gets fold_in(PRNGKey(seed), i) whatever num_seeds is."""
    base = jax.random.PRNGKey(seed)
    return jnp.stack([jax.random.fold_in(base, i) for i in range(num_seeds)])


def over_seeds(fn):
    """fn(per_seed, *shared) -> the same over a leading seed axis of its first argument only."""

    def batched(first, *rest):
        return jax.vmap(lambda x: fn(x, *rest))(first)

    return batched


def device_summary() -> dict:
    d = jax.devices()[0]
    return {
        "platform": d.platform,
        "device_kind": d.device_kind,
        "device_count": jax.device_count(),
    }


def device_memory_bytes() -> int | None:
    """Memory the first device can hold, where the backend says (GPUs do); else host memory."""
    stats = jax.devices()[0].memory_stats() if hasattr(jax.devices()[0], "memory_stats") else None
    if stats and "bytes_limit" in stats:
        return int(stats["bytes_limit"])
    try:
        import os

        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return None
