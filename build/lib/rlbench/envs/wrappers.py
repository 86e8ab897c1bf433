"""Time limit and auto-reset for training, with truncation kept apart from termination.

``TrainEnv`` wraps one unbatched environment. Its ``TimeStep`` carries both the observation the
policy acts on next (already reset where an episode ended) and ``final_obs``, the true next
observation of the transition, so learners can bootstrap from it at a time-limit cut-off. An
episode that ends is replaced by a fresh random initial state drawn from the wrapper's own key.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from brax.envs.base import Env, State
from flax import struct

from rlbench.envs.locomotion import INFO_KEYS


@struct.dataclass
class TimeStep:
    """One environment's state between steps (add leading axes with vmap).

    obs [obs]: observation to act on (first of a new episode where the last one ended).
    final_obs [obs]: the transition's real next observation (before any reset).
    reward, terminated, truncated []: of the last transition; terminated and truncated never both 1.
    episode_return, episode_length []: running totals of the episode now in progress.
    done_return, done_length []: totals of the episode that ended at this step (valid where done).
    info: per-step reward terms and pose (``INFO_KEYS``) of the last transition.
    """

    env_state: State
    obs: jax.Array
    final_obs: jax.Array
    reward: jax.Array
    terminated: jax.Array
    truncated: jax.Array
    episode_return: jax.Array
    episode_length: jax.Array
    done_return: jax.Array
    done_length: jax.Array
    info: dict
    key: jax.Array

    @property
    def done(self) -> jax.Array:
        return jnp.maximum(self.terminated, self.truncated)


class TrainEnv:
    """Episode time limit plus auto-reset to a freshly drawn initial state."""

    def __init__(self, env: Env, episode_length: int = 1000):
        if episode_length < 1:
            raise ValueError(f"episode_length must be >= 1, got {episode_length}")
        self.env = env
        self.episode_length = episode_length

    @property
    def observation_size(self) -> int:
        return self.env.observation_size

    @property
    def action_size(self) -> int:
        return self.env.action_size

    def reset(self, key: jax.Array) -> TimeStep:
        key, reset_key = jax.random.split(key)
        s = self.env.reset(reset_key)
        zero = jnp.zeros((), jnp.float32)
        return TimeStep(
            env_state=s,
            obs=s.obs,
            final_obs=s.obs,
            reward=zero,
            terminated=zero,
            truncated=zero,
            episode_return=zero,
            episode_length=jnp.zeros((), jnp.int32),
            done_return=zero,
            done_length=jnp.zeros((), jnp.int32),
            info={k: s.metrics[k] for k in INFO_KEYS},
            key=key,
        )

    def step(self, ts: TimeStep, action: jax.Array) -> TimeStep:
        """TimeStep, action [act] -> TimeStep. Action is passed to the environment unchanged."""
        nxt = self.env.step(ts.env_state, action)
        length = ts.episode_length + 1
        ret = ts.episode_return + nxt.reward.astype(jnp.float32)
        terminated = nxt.done.astype(jnp.float32)
        # A time-limit cut-off that coincides with a termination is a termination.
        truncated = jnp.where((length >= self.episode_length) & (terminated == 0), 1.0, 0.0).astype(
            jnp.float32
        )
        done = jnp.maximum(terminated, truncated) > 0

        key, reset_key = jax.random.split(ts.key)
        fresh = self.env.reset(reset_key)
        env_state = jax.tree.map(lambda a, b: jnp.where(done, a, b), fresh, nxt)
        return TimeStep(
            env_state=env_state,
            obs=env_state.obs,
            final_obs=nxt.obs,
            reward=nxt.reward.astype(jnp.float32),
            terminated=terminated,
            truncated=truncated,
            episode_return=jnp.where(done, 0.0, ret),
            episode_length=jnp.where(done, 0, length),
            done_return=jnp.where(done, ret, 0.0),
            done_length=jnp.where(done, length, 0),
            info={k: nxt.metrics[k] for k in INFO_KEYS},
            key=key,
        )
