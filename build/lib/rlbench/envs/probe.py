"""A tiny point-mass task for fast CPU tests of the learners (compiles in well under a second).

A mass on a line, pushed by a force in [-1, 1], is rewarded for staying near the origin:
r = 1 - x^2 - 0.01 |a|^2. It terminates when |x| > 2. A random policy drifts away and scores little;
a learned one holds it near 0 for the whole episode, so learning shows up plainly in the returns.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from brax.envs.base import Env, State

from rlbench.envs.locomotion import INFO_KEYS


class PointMass(Env):
    dt = 0.1

    @property
    def observation_size(self) -> int:
        return 2

    @property
    def action_size(self) -> int:
        return 1

    @property
    def backend(self) -> str:
        return "jax"

    def reset(self, rng: jax.Array) -> State:
        x = jax.random.uniform(rng, (), minval=-1.0, maxval=1.0)
        obs = jnp.stack([x, jnp.zeros(())])
        zero = jnp.zeros(())
        return State(None, obs, zero, zero, {k: zero for k in INFO_KEYS}, {})

    def step(self, state: State, action: jax.Array) -> State:
        if action.shape != (1,):
            raise ValueError(f"action must have shape (1,); got {action.shape}")
        x, v = state.obs
        v = 0.9 * v + self.dt * 2.0 * action[0]
        x = x + self.dt * v
        ctrl = 0.01 * jnp.sum(jnp.square(action))
        reward = 1.0 - jnp.square(x) - ctrl
        done = (jnp.abs(x) > 2.0).astype(jnp.float32)
        metrics = {k: jnp.zeros(()) for k in INFO_KEYS}
        metrics.update(
            forward_reward=1.0 - jnp.square(x), ctrl_cost=ctrl, x_position=x, x_velocity=v
        )
        # merged, so keys a wrapper keeps in metrics (Brax's training wrappers add some) survive
        metrics = {**state.metrics, **metrics}
        return state.replace(obs=jnp.stack([x, v]), reward=reward, done=done, metrics=metrics)
