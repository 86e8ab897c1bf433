"""Gymnasium's Hopper-v4, HalfCheetah-v4, Walker2d-v4 and Ant-v4 on MuJoCo-MJX.

The model files are the ones the installed gymnasium package ships (never copied), and every number
below mirrors gymnasium/envs/mujoco/{hopper,half_cheetah,walker2d,ant}_v4.py: frame skip, reward
weights, healthy checks, reset noise and observation layout (Ant-v4 without its contact forces,
as v4's default leaves them out). Each environment is a single, unbatched instance with pure
``reset(key)`` and ``step(state, action)``; batching is ``jax.vmap``. The class follows Brax's ``Env``
interface (state is ``brax.envs.base.State`` holding an ``mjx.Data``), so Brax's trainers can drive it.

Time limits and auto-reset are not here: see ``rlbench.envs.wrappers``. ``done`` is termination only.
"""

from __future__ import annotations

from contextlib import nullcontext

import jax
import jax.numpy as jnp
import mujoco
from brax.envs.base import Env, State
from mujoco import mjx

from rlbench.envs import contact_frames, cpu_lapack, integrator
from rlbench.envs.specs import (  # noqa: F401 - the bodies are this module's too
    ANT_V4,
    HALFCHEETAH_V4,
    HOPPER_V4,
    INFO_KEYS,
    SPECS,
    WALKER2D_V4,
    LocomotionSpec,
    gymnasium_asset,
)


class MjxLocomotion(Env):
    """One Gymnasium-v4 locomotion task on MJX.

    Args:
      spec: the task's constants.
      solver_iterations / ls_iterations: optional overrides of the model's constraint-solver settings
        (None keeps the model file's values, which is what parity with Gymnasium needs).
      rk4: how an RK4 body steps: ``rolled``, its stages in one loop (``rlbench.envs.integrator``),
        or ``mjx``, ``mjx.step`` itself (benchmarks/physics.py compares the two).
    """

    def __init__(
        self,
        spec: LocomotionSpec,
        solver_iterations: int | None = None,
        ls_iterations: int | None = None,
        rk4: str = "rolled",
    ):
        cpu_lapack.install()  # before anything lowers: jaxlib 0.10 CPU LAPACK can deadlock
        self.spec = spec
        mj_model = mujoco.MjModel.from_xml_path(gymnasium_asset(spec.xml))
        if solver_iterations is not None:
            mj_model.opt.iterations = solver_iterations
        if ls_iterations is not None:
            mj_model.opt.ls_iterations = ls_iterations
        self.mj_model = mj_model
        self.rk4 = rk4
        self.sys = mjx.put_model(mj_model)
        self.init_qpos = jnp.asarray(mj_model.qpos0)
        self.init_qvel = jnp.zeros(mj_model.nv)
        self.torso_id = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, "torso")
        self.dt = mj_model.opt.timestep * spec.frame_skip

    # -- Brax Env interface -------------------------------------------------------------------
    @property
    def observation_size(self) -> int:
        return self.mj_model.nq - self.spec.obs_skip_qpos + self.mj_model.nv

    @property
    def action_size(self) -> int:
        return self.mj_model.nu

    @property
    def backend(self) -> str:
        return "mjx"

    def reset(self, rng: jax.Array) -> State:
        """rng: key -> State with obs [obs_size]. Noise drawn as gymnasium's reset_model draws it."""
        nq, nv = self.mj_model.nq, self.mj_model.nv
        noise = self.spec.reset_noise_scale
        k_pos, k_vel = jax.random.split(rng)
        qpos = self.init_qpos + jax.random.uniform(k_pos, (nq,), minval=-noise, maxval=noise)
        if self.spec.qvel_noise == "uniform":
            qvel = self.init_qvel + jax.random.uniform(k_vel, (nv,), minval=-noise, maxval=noise)
        else:
            qvel = self.init_qvel + noise * jax.random.normal(k_vel, (nv,))
        return self.reset_to(qpos, qvel)

    def reset_to(self, qpos: jax.Array, qvel: jax.Array) -> State:
        """State at the given joint positions [nq] and velocities [nv] (gymnasium's set_state)."""
        data = mjx.make_data(self.sys).replace(qpos=qpos, qvel=qvel)
        # Gymnasium's set_state runs mj_forward; only its kinematics (body positions) are read
        # before the next step, whose own forward pass recomputes everything else from qpos and
        # qvel (the solver warm-starts from qacc_warmstart, which forward never writes), so the
        # trajectory is bit-identical. Kinematics alone keeps a second copy of the constraint
        # solver out of every program that resets: the initial states' and the auto-reset's
        # inside each training step (tests/test_envs.py compares the two resets' next steps).
        data = mjx.kinematics(self.sys, data)
        zero = jnp.zeros((), dtype=qpos.dtype)
        metrics = {k: zero for k in INFO_KEYS}
        metrics.update(self._pose(data))
        if self.spec.planar:
            obs = self._obs(data)
        else:  # MJX normalises a free joint's quaternion in qpos; gymnasium observes it as set
            obs = self._obs(data.replace(qpos=qpos))
        return State(data, obs, zero, zero, metrics, {})

    def step(self, state: State, action: jax.Array) -> State:
        """State, action [action_size] -> next State; ``done`` is 1.0 on termination only."""
        if action.shape != (self.action_size,):
            raise ValueError(
                f"action must have shape ({self.action_size},) for this environment (vmap for a "
                f"batch); got {action.shape}"
            )
        data0 = state.pipeline_state
        data = data0.replace(ctrl=action.astype(data0.ctrl.dtype))
        frames = (
            contact_frames.mujoco_frames() if self.spec.mujoco_capsule_frames else nullcontext()
        )
        with frames:  # MJX picks its collision functions while this traces
            data = jax.lax.fori_loop(0, self.spec.frame_skip, lambda _, d: self._physics(d), data)

        if self.spec.x_from_torso:
            x_velocity = (data.xpos[self.torso_id, 0] - data0.xpos[self.torso_id, 0]) / self.dt
        else:
            x_velocity = (data.qpos[0] - data0.qpos[0]) / self.dt
        forward_reward = self.spec.forward_reward_weight * x_velocity
        ctrl_cost = self.spec.ctrl_cost_weight * jnp.sum(jnp.square(action))
        healthy = self._is_healthy(data)
        # gymnasium: float(is_healthy or terminate_when_unhealthy) * healthy_reward
        healthy_reward = jnp.where(
            healthy | self.spec.terminate_when_unhealthy, self.spec.healthy_reward, 0.0
        ).astype(forward_reward.dtype)
        reward = forward_reward + healthy_reward - ctrl_cost
        if self.spec.terminate_when_unhealthy:
            done = 1.0 - healthy.astype(reward.dtype)
        else:
            done = jnp.zeros_like(reward)
        metrics = {
            "forward_reward": forward_reward,
            "ctrl_cost": ctrl_cost,
            "healthy_reward": healthy_reward,
            "x_velocity": x_velocity,
            **self._pose(data),
        }
        # merged, so keys a wrapper keeps in metrics (Brax's training wrappers add some) survive
        return state.replace(
            pipeline_state=data,
            obs=self._obs(data),
            reward=reward,
            done=done,
            metrics={**state.metrics, **metrics},
        )

    # -- pieces --------------------------------------------------------------------------------
    def _physics(self, data: mjx.Data) -> mjx.Data:
        """One MuJoCo timestep: ``mjx.step``, or for an RK4 body the same step with its four
        stages in one rolled loop (``rlbench.envs.integrator``: a quarter of the program)."""
        if self.rk4 == "rolled" and integrator.uses_rk4(self.mj_model):  # read as it traces
            return integrator.rk4_step(self.sys, self.mj_model.jnt_type, data)
        return mjx.step(self.sys, data)

    def _obs(self, data: mjx.Data) -> jax.Array:
        qvel = data.qvel
        if self.spec.obs_qvel_clip is not None:
            qvel = jnp.clip(qvel, -self.spec.obs_qvel_clip, self.spec.obs_qvel_clip)
        return jnp.concatenate([data.qpos[self.spec.obs_skip_qpos :], qvel])

    def _pose(self, data: mjx.Data) -> dict[str, jax.Array]:
        return {
            "x_position": data.qpos[0],
            "torso_height": data.xpos[self.torso_id, 2],
            "torso_angle": data.qpos[2] if self.spec.planar else torso_tilt(data.qpos[3:7]),
        }

    def _is_healthy(self, data: mjx.Data) -> jax.Array:
        s = self.spec
        z, lo, hi = data.qpos[s.z_index], *s.healthy_z_range
        state = jnp.concatenate([data.qpos, data.qvel])
        healthy = jnp.bool_(True)
        if s.healthy_state_range is not None:
            low, high = s.healthy_state_range
            healthy = healthy & jnp.all((low < state[2:]) & (state[2:] < high))
        if s.healthy_inclusive:
            healthy = healthy & jnp.all(jnp.isfinite(state)) & (lo <= z) & (z <= hi)
        else:
            healthy = healthy & (lo < z) & (z < hi)
        if s.healthy_angle_range is not None:
            angle, (low, high) = data.qpos[2], s.healthy_angle_range
            healthy = healthy & (low < angle) & (angle < high)
        return healthy


def torso_tilt(quat: jax.Array) -> jax.Array:
    """The angle (rad) between a free body's up axis and the world's, from its orientation
    quaternion (w, x, y, z): 0 upright, pi upside down."""
    w, x, y, z = quat
    up_z = 1.0 - 2.0 * (x * x + y * y)
    return jnp.arccos(jnp.clip(up_z, -1.0, 1.0))


class BraxModelEnv(Env):
    """Brax's own port of a task (``brax.envs.get_environment(name, backend='mjx')``), for comparison.

    Adds the same per-step metrics as ``MjxLocomotion`` so that analysis code reads either one.
    """

    _TERMS = {
        "hopper": ("reward_forward", "reward_ctrl", "reward_healthy"),
        "halfcheetah": ("reward_run", "reward_ctrl", None),
        "walker2d": ("reward_forward", "reward_ctrl", "reward_healthy"),
        "ant": ("reward_forward", "reward_ctrl", "reward_survive"),
    }

    def __init__(self, name: str):
        from brax import envs as brax_envs

        cpu_lapack.install()
        self.name = name
        self.inner = brax_envs.get_environment(name, backend="mjx")
        self.dt = float(self.inner.dt)
        mj_model = self.inner.sys.mj_model
        self.mj_model = mj_model
        self.torso_id = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, "torso")

    @property
    def observation_size(self) -> int:
        return self.inner.observation_size

    @property
    def action_size(self) -> int:
        return self.inner.action_size

    @property
    def backend(self) -> str:
        return "mjx"

    def reset(self, rng: jax.Array) -> State:
        return self._with_metrics(self.inner.reset(rng))

    def step(self, state: State, action: jax.Array) -> State:
        if action.shape != (self.action_size,):
            raise ValueError(f"action must have shape ({self.action_size},); got {action.shape}")
        return self._with_metrics(self.inner.step(state, action))

    def _with_metrics(self, state: State) -> State:
        fwd, ctrl, healthy = self._TERMS[self.name]
        data = state.pipeline_state
        zero = jnp.zeros_like(state.reward)
        metrics = dict(state.metrics)
        metrics.update(
            forward_reward=state.metrics[fwd],
            ctrl_cost=-state.metrics[ctrl],
            healthy_reward=state.metrics[healthy] if healthy else zero,
            x_position=data.qpos[0],
            x_velocity=state.metrics["x_velocity"],
            torso_height=data.xpos[self.torso_id, 2],
            torso_angle=data.qpos[2] if self.name != "ant" else torso_tilt(data.qpos[3:7]),
        )
        return state.replace(metrics=metrics)
