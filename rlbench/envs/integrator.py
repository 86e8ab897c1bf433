"""One MJX physics step with the RK4 integrator's four stages in one rolled loop.

Gymnasium's Hopper, Walker2d and Ant integrate with RK4 (HalfCheetah with Euler). ``mjx.step``
runs a forward pass at the current state and then RK4's three further stages in a scan unrolled
three times, so every program that steps such a body holds four copies of the forward dynamics
(collision, constraint solver and all): on a 2-core CPU Hopper's batched step compiled in 2.3x
HalfCheetah's time, and on a GPU the study's Hopper runs compiled in twice HalfCheetah's
(benchmarks/results/compile_h200.json). ``rk4_step`` makes the same four forward passes as stages
of one loop that is not unrolled, the first stage at the state itself, so the program holds one.

The arithmetic is MuJoCo's ``mj_RungeKutta`` as MJX 3.17 writes it: the stages' states from the
Butcher tableau, each stage warm-started from the step's ``qacc_warmstart``, the weighted sums
of velocity and acceleration, the step's derived quantities (positions of bodies, contacts)
those of the last stage, and ``qacc_warmstart`` the last stage's acceleration. tests/test_envs.py
checks it against the textbook RK4 of MuJoCo's own passes on Ant (to 1e-15, free joint
included), and Hopper and Walker2d against Gymnasium step for step.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

# the classic RK4 tableau: stage i's state is the start plus A[i] * dt times stage i-1's
# derivative (A's diagonal below it), taken at time t + C[i] * dt; the step adds B-weighted
# derivatives of the four stages
_A = np.array([0.0, 0.5, 0.5, 1.0])
_B = np.array([1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0])
_C = np.array([0.0, 0.5, 0.5, 1.0])

_FREE, _BALL = int(mujoco.mjtJoint.mjJNT_FREE), int(mujoco.mjtJoint.mjJNT_BALL)


def uses_rk4(mj_model: mujoco.MjModel) -> bool:
    """Whether the model integrates with RK4 and has no actuator activations (``na == 0``, as in
    every body here): the case ``rk4_step`` covers."""
    return mj_model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4 and mj_model.na == 0


def _unit(v: jax.Array) -> tuple[jax.Array, jax.Array]:
    """(v [k] over its norm, the norm), a zero vector left zero."""
    n = jnp.linalg.norm(v)
    return v / (n + 1e-6 * (n == 0.0)), n


def _quat_integrate(q: jax.Array, w: jax.Array, dt) -> jax.Array:
    """Unit quaternion q [4] (w, x, y, z) turned by local angular velocity w [3] for dt."""
    axis, n = _unit(w)
    half = 0.5 * dt * n
    r = jnp.concatenate([jnp.cos(half)[None], axis * jnp.sin(half)])
    p = jnp.array(
        [
            q[0] * r[0] - q[1] * r[1] - q[2] * r[2] - q[3] * r[3],
            q[0] * r[1] + q[1] * r[0] + q[2] * r[3] - q[3] * r[2],
            q[0] * r[2] - q[1] * r[3] + q[2] * r[0] + q[3] * r[1],
            q[0] * r[3] + q[1] * r[2] - q[2] * r[1] + q[3] * r[0],
        ]
    )
    return _unit(p)[0]


def integrate_pos(jnt_type: np.ndarray, qpos: jax.Array, qvel: jax.Array, dt) -> jax.Array:
    """Joint positions qpos [nq] moved by velocities qvel [nv] for dt, joint by joint (slide
    and hinge linearly, a ball's and a free joint's orientation on the unit quaternions)."""
    parts, qi, vi = [], 0, 0
    for t in jnt_type:
        if t == _FREE:
            parts += [qpos[qi : qi + 3] + dt * qvel[vi : vi + 3]]
            parts += [_quat_integrate(qpos[qi + 3 : qi + 7], qvel[vi + 3 : vi + 6], dt)]
            qi, vi = qi + 7, vi + 6
        elif t == _BALL:
            parts += [_quat_integrate(qpos[qi : qi + 4], qvel[vi : vi + 3], dt)]
            qi, vi = qi + 4, vi + 3
        else:
            parts += [(qpos[qi] + dt * qvel[vi])[None]]
            qi, vi = qi + 1, vi + 1
    return jnp.concatenate(parts)


def rk4_step(sys: mjx.Model, jnt_type: np.ndarray, data: mjx.Data) -> mjx.Data:
    """One RK4 step of an unbatched ``data``, as ``mjx.step``; jnt_type: the model's joint
    types (``mj_model.jnt_type``), which shape the position update."""
    dt = sys.opt.timestep
    tableau = jnp.asarray(np.stack([_A, _B, _C], axis=1), dtype=data.qvel.dtype)

    def stage(carry, abc):
        i, start, d, sums = carry
        a, b, c = abc[0], abc[1], abc[2]
        qpos0, qvel0, time0 = start
        # stage i's state from the start and the last stage's derivative; stage 0 is the state
        # itself (its forward pass is the step's own)
        first = i == 0
        x = d.replace(
            qpos=jnp.where(first, data.qpos, integrate_pos(jnt_type, qpos0, a * d.qvel, dt)),
            qvel=jnp.where(first, data.qvel, qvel0 + a * d.qacc * dt),
            time=jnp.where(first, data.time, time0 + c * dt),
        )
        # as the input's dtypes: MJX may write contacts' geom ids wider than put_data made them
        d = jax.tree_util.tree_map(lambda n, o: n.astype(o.dtype), mjx.forward(sys, x), x)
        start = jax.tree_util.tree_map(
            lambda s, n: jnp.where(first, n, s), start, (d.qpos, d.qvel, d.time)
        )
        sums = jax.tree_util.tree_map(lambda s, k: s + b * k, sums, (d.qvel, d.qacc))
        return (i + 1, start, d, sums), None

    start = (data.qpos, data.qvel, data.time)
    sums = (jnp.zeros_like(data.qvel), jnp.zeros_like(data.qvel))
    (_, start, d, (qvel_sum, qacc_sum)), _ = jax.lax.scan(
        stage, (jnp.int32(0), start, data, sums), tableau
    )
    qpos0, qvel0, time0 = start
    return d.replace(
        qpos=integrate_pos(jnt_type, qpos0, qvel_sum, dt),
        qvel=qvel0 + qacc_sum * dt,
        time=time0 + dt,
        qacc_warmstart=d.qacc,
    )
