"""PPO's state record, its transition record, and what a program holds fixed (``PPOSpec``: the
networks and the optimiser, built once from the config), with the Gaussian policy's log-density
and entropy."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp
import optax
from flax import struct

from rlbench.algos.ppo.config import PPOConfig
from rlbench.core.networks import GaussianPolicy, ValueNet
from rlbench.core.normalize import RunningStats
from rlbench.envs import TimeStep


@struct.dataclass
class PPOState:
    """Everything one seed's PPO carries from iteration to iteration."""

    params: dict  # {"actor": ..., "critic": ...}
    opt_state: optax.OptState
    obs_stats: RunningStats
    return_stats: RunningStats  # [1]: of the discounted returns, for normalize_reward
    discounted_return: jax.Array  # [num_envs]: each environment's running discounted reward sum
    env_state: TimeStep  # leaves [num_envs, ...]
    key: jax.Array
    env_steps: jax.Array  # [] int32
    episodes: jax.Array  # [] int32
    diverged: jax.Array  # [] bool: a loss or parameter became non-finite


class Transition(NamedTuple):
    """One rollout step of every environment: leaves [num_envs, ...] (stacked to [T, num_envs])."""

    obs: jax.Array
    action: jax.Array
    log_prob: jax.Array
    value: jax.Array
    reward: jax.Array
    terminated: jax.Array
    truncated: jax.Array
    final_obs: jax.Array
    done_return: jax.Array
    done_length: jax.Array

    @property
    def done(self) -> jax.Array:
        """[T, E]: the episode ended at this step (termination or time limit)."""
        return jnp.maximum(self.terminated, self.truncated)


def networks(cfg: PPOConfig, action_size: int) -> tuple[GaussianPolicy, ValueNet]:
    actor = GaussianPolicy(
        cfg.actor_hidden, action_size, cfg.activation, cfg.learn_std, cfg.init_std
    )
    return actor, ValueNet(cfg.critic_hidden, cfg.activation)


@dataclass(frozen=True)
class PPOSpec:
    """What a PPO program holds fixed, built once from its config (``spec``) and passed to the
    functions below: the config, the action size, the two networks and the optimiser."""

    cfg: PPOConfig
    action_size: int
    actor: GaussianPolicy
    critic: ValueNet
    tx: optax.GradientTransformation


def spec(cfg: PPOConfig, action_size: int) -> PPOSpec:
    return PPOSpec(cfg, action_size, *networks(cfg, action_size), optimizer(cfg))


def learning_rate_schedule(cfg: PPOConfig) -> optax.Schedule:
    if not cfg.anneal_lr:
        return optax.constant_schedule(cfg.learning_rate)
    updates = cfg.num_iterations * cfg.num_epochs * cfg.num_minibatches
    return optax.linear_schedule(cfg.learning_rate, 0.0, updates)


def optimizer(cfg: PPOConfig) -> optax.GradientTransformation:
    adam = optax.adam(learning_rate_schedule(cfg), eps=1e-5)
    if cfg.max_grad_norm > 0:
        return optax.chain(optax.clip_by_global_norm(cfg.max_grad_norm), adam)
    return adam


def gaussian_log_prob(action: jax.Array, mean: jax.Array, log_std: jax.Array) -> jax.Array:
    """Diagonal Gaussian log-density; [..., A] -> [...]."""
    z = (action - mean) * jnp.exp(-log_std)
    return jnp.sum(-0.5 * jnp.square(z) - log_std - 0.5 * jnp.log(2.0 * jnp.pi), axis=-1)


def gaussian_entropy(log_std: jax.Array) -> jax.Array:
    """[..., A] -> [...]."""
    return jnp.sum(log_std + 0.5 * (1.0 + jnp.log(2.0 * jnp.pi)), axis=-1)
