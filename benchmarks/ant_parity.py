"""Ant-v4 in MJX against MuJoCo (docs/environments.md, "Ant"), in float64 on the CPU:

- the forward pass at Ant's first ground contact (Gymnasium's model and state): |qacc| gap of
  MJX against mj_forward with MJX's own plane-capsule frames, with MuJoCo's
  (rlbench/envs/contact_frames.py), and, with MJX's frames, under an elliptic cone and without
  friction (where a contact's frame cannot matter);
- one RK4 step with constraints off: mjx.step and mj_step against an RK4 assembled from
  MuJoCo's own mj_forward and mj_integratePos;
- rlbench's Ant against Gymnasium's Ant-v4, full-range random actions, seeds 3 to 5: the largest
  observation or reward error by steps 5, 10 and 20, with Gymnasium's RK4 and with Euler on both.

  python benchmarks/ant_parity.py --out benchmarks/results/ant_parity_cpu.json
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

import gymnasium as gym  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from mujoco import mjx  # noqa: E402

from benchmarks.common import environment_record  # noqa: E402
from rlbench.envs.contact_frames import mujoco_frames  # noqa: E402
from rlbench.envs.locomotion import ANT_V4, MjxLocomotion  # noqa: E402


def first_contact_state(model=None):
    """Gymnasium's Ant-v4 (seed 3) stepped with small random actions until it touches down."""
    g = gym.make("Ant-v4").unwrapped
    g.reset(seed=3)
    rng = np.random.default_rng(7)
    while g.data.ncon == 0:
        g.step(rng.uniform(-0.3, 0.3, g.model.nu))
    return g


def qacc_gap(m, d, frames: bool) -> float:
    def traced(mx, dx):  # a new function per call: jit's cache keys on it
        with mujoco_frames() if frames else contextlib.nullcontext():
            return mjx.forward(mx, dx)

    mujoco.mj_forward(m, d)
    dx = jax.jit(traced)(mjx.put_model(m), mjx.put_data(m, d))
    return float(np.abs(np.asarray(dx.qacc) - d.qacc).max())


def forward_gaps() -> dict:
    out = {}
    for name, frames, change in (
        ("mjx_frames", False, None),
        ("mujoco_frames", True, None),
        ("mjx_frames_elliptic_cone", False, ("cone", int(mujoco.mjtCone.mjCONE_ELLIPTIC))),
        ("mjx_frames_frictionless", False, ("condim", 1)),
    ):
        g = first_contact_state()
        m = g.model
        if change and change[0] == "cone":
            m.opt.cone = change[1]
        elif change:
            m.geom_condim[:] = change[1]
        out[name] = qacc_gap(m, g.data, frames)
    return out


def rk4_gaps() -> dict:
    g = gym.make("Ant-v4").unwrapped
    g.reset(seed=3)
    m = g.model
    m.opt.disableflags = int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = g.data.qpos, g.data.qvel
    d.qpos[3:7] /= np.linalg.norm(d.qpos[3:7])
    d.ctrl[:] = np.random.default_rng(7).uniform(-1.0, 1.0, m.nu)
    mujoco.mj_forward(m, d)
    h, q0, v0 = m.opt.timestep, d.qpos.copy(), d.qvel.copy()
    vels, accs = [v0], [d.qacc.copy()]
    stage = mujoco.MjData(m)
    stage.ctrl[:] = d.ctrl
    for a in (0.5, 0.5, 1.0):
        stage.qpos[:] = q0
        mujoco.mj_integratePos(m, stage.qpos, a * vels[-1], h)
        stage.qvel[:] = v0 + h * a * accs[-1]
        mujoco.mj_forward(m, stage)
        vels.append(stage.qvel.copy())
        accs.append(stage.qacc.copy())
    textbook = q0.copy()
    weights = (1 / 6, 1 / 3, 1 / 3, 1 / 6)
    mujoco.mj_integratePos(m, textbook, sum(w * v for w, v in zip(weights, vels, strict=True)), h)
    stepped = np.asarray(jax.jit(mjx.step)(mjx.put_model(m), mjx.put_data(m, d)).qpos)
    mujoco.mj_step(m, d)
    return {
        "mjx_step_vs_textbook_qpos": float(np.abs(stepped - textbook).max()),
        "mj_step_vs_textbook_quaternion": float(np.abs(d.qpos[3:7] - textbook[3:7]).max()),
    }


def trajectory_errors(integrator: int | None, steps=(5, 10, 20)) -> dict:
    out = {}
    for seed in (3, 4, 5):
        env = MjxLocomotion(ANT_V4)
        g = gym.make("Ant-v4").unwrapped
        if integrator is not None:
            env.mj_model.opt.integrator = integrator
            env.sys = mjx.put_model(env.mj_model)
            g.model.opt.integrator = integrator
        g.reset(seed=seed)
        state = jax.jit(env.reset_to)(jnp.asarray(g.data.qpos), jnp.asarray(g.data.qvel))
        step = jax.jit(env.step)
        rng = np.random.default_rng(seed)
        worst, row = 0.0, {}
        for t in range(max(steps)):
            action = rng.uniform(-1.0, 1.0, env.action_size)
            obs, reward, terminated, _, _ = g.step(action)
            state = step(state, jnp.asarray(action))
            err = max(np.abs(np.asarray(state.obs) - obs).max(), abs(float(state.reward) - reward))
            worst = max(worst, float(err))
            if t + 1 in steps:
                row[str(t + 1)] = worst
            if terminated or bool(state.done):
                break
        out[str(seed)] = row
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="benchmarks/results/ant_parity_cpu.json")
    args = p.parse_args()
    record = {
        **environment_record(sys.argv),
        "forward_qacc_gap_at_first_contact": forward_gaps(),
        "rk4_one_step": rk4_gaps(),
        "env_max_error_by_step": {
            "gymnasium_rk4": trajectory_errors(None),
            "euler_both": trajectory_errors(int(mujoco.mjtIntegrator.mjINT_EULER)),
        },
    }
    with open(args.out, "w") as f:
        json.dump(record, f, indent=2)
    print(json.dumps({k: v for k, v in record.items() if k not in ("versions",)}, indent=1)[-2500:])


if __name__ == "__main__":
    main()
