"""The one place where seeds become a batch axis, and where that axis is placed on devices.

``over_seeds(fn)`` turns a one-seed function into a seed-batched one; everything else in rlbench is
written for a single seed. Keys are raw uint32 keys so that a whole batched state checkpoints as
plain arrays.

``SeedSharding`` spreads that seed axis over devices with JAX's own SPMD partitioner: a 1-D
``Mesh`` named ``seed`` and a ``NamedSharding`` that splits every leaf's leading axis. Seeds never
talk to each other, so XLA partitions the vmapped program without any communication; algorithm
code is unchanged. Across hosts the same mesh spans every process's devices once
``maybe_initialize_distributed`` has run.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np

SEED_AXIS = "seed"


def seed_keys(seed: int, num_seeds: int) -> jax.Array:
    """[num_seeds, 2] uint32 keys; trial i gets fold_in(PRNGKey(seed), i) whatever num_seeds is."""
    base = jax.random.PRNGKey(seed)
    return jnp.stack([jax.random.fold_in(base, i) for i in range(num_seeds)])


def over_seeds(fn, batched: int = 1):
    """fn(*per_seed, *shared) -> the same over a leading seed axis of its first ``batched``
    arguments (a trial's state, and a swept run's values, ``rlbench.training.trials``) only."""

    def over(*args):
        per_seed, rest = args[:batched], args[batched:]
        return jax.vmap(lambda *x: fn(*x, *rest))(*per_seed)

    return over


# -- placement over devices ---------------------------------------------------------------------


def maybe_initialize_distributed() -> bool:
    """Join a multi-host job when the environment describes one; a no-op on one host.

    Reads JAX_COORDINATOR_ADDRESS, JAX_NUM_PROCESSES and JAX_PROCESS_ID (all three, explicitly), or
    lets JAX detect a Slurm allocation of more than one task (SLURM_NTASKS > 1). Must run before
    anything touches a device. Returns whether it initialised.
    """
    addr = os.environ.get("JAX_COORDINATOR_ADDRESS")
    if addr:
        missing = [k for k in ("JAX_NUM_PROCESSES", "JAX_PROCESS_ID") if k not in os.environ]
        if missing:
            raise ValueError(
                f"JAX_COORDINATOR_ADDRESS is set but {missing} are not; set all three "
                "(coordinator host:port, number of processes, this process's id from 0)"
            )
        jax.distributed.initialize(
            coordinator_address=addr,
            num_processes=int(os.environ["JAX_NUM_PROCESSES"]),
            process_id=int(os.environ["JAX_PROCESS_ID"]),
        )
        return True
    if int(os.environ.get("SLURM_NTASKS", "1")) > 1:
        jax.distributed.initialize()  # JAX reads the Slurm variables itself
        return True
    return False


def select_devices(devices: str | int) -> list:
    """``devices``: "all" or a positive count -> the devices the seed axis is spread over."""
    available = jax.devices()
    if devices == "all":
        return available
    if isinstance(devices, bool) or not isinstance(devices, int) or devices < 1:
        raise ValueError(f"devices must be 'all' or a positive integer; got {devices!r}")
    if devices > len(available):
        raise ValueError(
            f"devices={devices} but only {len(available)} {available[0].platform} device(s) are "
            f"visible; use devices=all or a number up to {len(available)}"
        )
    return available[:devices]


def check_divisible(seeds: int, num_devices: int) -> None:
    """Seeds are split evenly over devices; anything else is refused (no padded, fake seeds)."""
    if seeds % num_devices:
        lower = (seeds // num_devices) * num_devices
        upper = lower + num_devices
        options = [x for x in (lower, upper) if x > 0]
        raise ValueError(
            f"seeds={seeds} does not divide over {num_devices} devices; use seeds="
            f"{' or seeds='.join(map(str, options))}, or devices=1"
        )


@dataclass(frozen=True)
class SeedSharding:
    """The seed axis split over a 1-D mesh of devices."""

    mesh: jax.sharding.Mesh

    @classmethod
    def create(cls, devices: str | int = "all", seeds: int | None = None) -> SeedSharding:
        """The mesh over ``devices`` ("all" or the first N)."""
        chosen = select_devices(devices)
        if seeds is not None:
            check_divisible(seeds, len(chosen))
        return cls(jax.sharding.Mesh(np.asarray(chosen), (SEED_AXIS,)))

    @property
    def num_devices(self) -> int:
        return self.mesh.devices.size

    @property
    def seeds(self) -> jax.sharding.NamedSharding:
        """Every leaf split along its leading (seed) axis."""
        return jax.sharding.NamedSharding(self.mesh, jax.sharding.PartitionSpec(SEED_AXIS))

    @property
    def replicated(self) -> jax.sharding.NamedSharding:
        return jax.sharding.NamedSharding(self.mesh, jax.sharding.PartitionSpec())

    def put(self, tree):
        """A seed-batched pytree (leaves [S, ...]) placed with its seeds split over the mesh."""
        return jax.device_put(tree, self.seeds)

    def jit(self, fn, num_shared: int = 0, donate: bool = False, batched: int = 1):
        """jit of fn(*seed_batched, *shared) with the seed axis of its first ``batched``
        arguments split over the mesh in and out; the ``num_shared`` later arguments (scalars
        such as an iteration index) are replicated; ``donate`` gives up the first argument."""
        return jax.jit(
            fn,
            in_shardings=(*([self.seeds] * batched), *([self.replicated] * num_shared)),
            out_shardings=self.seeds,
            donate_argnums=(0,) if donate else (),
        )


def to_host(tree):
    """Every leaf as a numpy array holding all seeds, from whichever processes hold them."""
    if jax.process_count() > 1:
        from jax.experimental import multihost_utils

        return jax.tree.map(np.asarray, multihost_utils.process_allgather(tree, tiled=True))
    return jax.tree.map(np.asarray, tree)


def is_main_process() -> bool:
    """The process that writes files and prints progress."""
    return jax.process_index() == 0


# -- what the devices are -----------------------------------------------------------------------


def device_memory_bytes() -> int | None:
    """Memory the first device can hold, where the backend says (GPUs do); else host memory."""
    d = jax.local_devices()[0]  # another process's devices report nothing here
    stats = d.memory_stats() if hasattr(d, "memory_stats") else None
    if stats and "bytes_limit" in stats:
        return int(stats["bytes_limit"])
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return None
