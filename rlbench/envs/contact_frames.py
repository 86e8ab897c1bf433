"""MuJoCo's contact frames for plane-capsule contacts, for the bodies that need them (Ant).

A contact's frame is its normal and two tangents; under a pyramidal friction cone (MuJoCo's
default, and every Gymnasium-v4 model's) the friction pyramid's four edges lie along the two
tangents, so the frame decides which way friction can push, not only how the result is written.
MuJoCo (``mjc_PlaneCapsule`` in engine_collision_primitive.c) always takes the first tangent
along the capsule's axis projected on the plane. MJX 3.17's ``plane_capsule`` does so only while
that projection is at least 0.5 long (the capsule within 60 degrees of the plane) and otherwise
takes the world y axis (or z), so a steep capsule on the floor gets a pyramid turned by some
angle against MuJoCo's and other friction forces: Ant's legs at their first ground contact
(docs/environments.md has the reproducer). In a body that moves in the x-z plane (Hopper,
HalfCheetah, Walker2d) the projected axis is the x axis, and MJX's fallback frame (y, -x) spans
the same four pyramid edges in another order, so those bodies keep MJX's own collider and their
programs stay exactly what they were.

``mujoco_frames()`` is a context manager: the plane-capsule contacts of any MJX step *traced*
inside it get MuJoCo's frames. It works at trace time through a context variable (each thread
has its own), because MJX picks its collision functions while JAX traces, from a table in
``mujoco.mjx._src.collision_driver``; the one entry for (plane, capsule) is wrapped once, on
first use, and outside the context it returns MJX's own result unchanged.
"""

from __future__ import annotations

import contextlib
import contextvars

import jax
import jax.numpy as jnp

_MUJOCO_FRAMES = contextvars.ContextVar("rlbench_mujoco_capsule_frames", default=False)
_MIN_NORM = 1e-15  # MuJoCo's mjMINVAL: below it the capsule stands on the plane's normal
_installed = False


def capsule_frame(normal: jax.Array, axis: jax.Array) -> tuple[jax.Array, jax.Array]:
    """MuJoCo's frame of a plane-capsule contact.

    Args:
      normal: [3] the plane's unit normal; axis: [3] the capsule's unit axis.
    Returns:
      (frame [3, 3], defined []): rows the normal, the axis projected on the plane
      (normalised), their cross product; ``defined`` is false for a capsule standing exactly
      on the normal (no projection), where the caller keeps MJX's frame.
    """
    proj = axis - normal * jnp.dot(normal, axis)
    norm = jnp.linalg.norm(proj)
    t1 = proj / jnp.maximum(norm, _MIN_NORM)
    return jnp.stack([normal, t1, jnp.cross(normal, t1)]), norm >= _MIN_NORM


def _install() -> None:
    """Wrap MJX's (plane, capsule) collider once so that it consults the context variable."""
    global _installed
    if _installed:
        return
    from mujoco.mjx._src import collision_driver
    from mujoco.mjx._src.types import GeomType

    key = (GeomType.PLANE, GeomType.CAPSULE)
    table = getattr(collision_driver, "_COLLISION_FUNC", None)
    if not isinstance(table, dict) or key not in table:
        raise RuntimeError(
            "rlbench's Ant needs MJX's collision table (mujoco.mjx._src.collision_driver."
            "_COLLISION_FUNC, as in mujoco-mjx 3.17); this MJX has none: install the version "
            "pyproject.toml pins"
        )
    mjx_collider = table[key]

    def plane_capsule(m, d, group, geom):
        """MJX's collider; inside ``mujoco_frames()`` with MuJoCo's frames.

        geom: [pairs, 2] geom ids (plane, capsule) -> dist [2 pairs], pos [2 pairs, 3],
        frame [2 pairs, 3, 3], each pair's two contacts (the capsule's two ends) adjacent.
        """
        dist, pos, frame = mjx_collider(m, d, group, geom)
        if not _MUJOCO_FRAMES.get():
            return dist, pos, frame
        normal = d.geom_xmat[geom[:, 0]][:, :, 2]
        axis = d.geom_xmat[geom[:, 1]][:, :, 2]
        ours, defined = jax.vmap(capsule_frame)(normal, axis)  # [pairs, 3, 3], [pairs]
        ours = jnp.repeat(ours, mjx_collider.ncon, axis=0)
        defined = jnp.repeat(defined, mjx_collider.ncon)[:, None, None]
        return dist, pos, jnp.where(defined, ours, frame)

    plane_capsule.ncon = mjx_collider.ncon
    table[key] = plane_capsule
    _installed = True


@contextlib.contextmanager
def mujoco_frames():
    """Within this block, MJX steps being traced give plane-capsule contacts MuJoCo's frames."""
    _install()
    token = _MUJOCO_FRAMES.set(True)
    try:
        yield
    finally:
        _MUJOCO_FRAMES.reset(token)
