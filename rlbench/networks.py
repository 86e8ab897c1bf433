"""Actor and critic networks (flax.linen), plain MLPs as in the study unless configured otherwise."""

from __future__ import annotations

from collections.abc import Sequence

import flax.linen as nn
import jax
import jax.numpy as jnp

ACTIVATIONS = {"relu": nn.relu, "tanh": nn.tanh, "elu": nn.elu, "silu": nn.silu}


class MLP(nn.Module):
    """[..., D] -> [..., out]: hidden layers with the activation, a linear output layer."""

    hidden: Sequence[int]
    out: int
    activation: str = "relu"
    out_scale: float = 1.0

    @nn.compact
    def __call__(self, x: jax.Array) -> jax.Array:
        act = ACTIVATIONS[self.activation]
        for width in self.hidden:
            x = act(nn.Dense(width, kernel_init=nn.initializers.orthogonal(jnp.sqrt(2.0)))(x))
        return nn.Dense(self.out, kernel_init=nn.initializers.orthogonal(self.out_scale))(x)


class GaussianPolicy(nn.Module):
    """PPO's policy: state-dependent mean, state-independent std (fixed, or a learned log-std).

    obs [..., D] -> (mean [..., A], log_std [..., A]).
    """

    hidden: Sequence[int]
    action_size: int
    activation: str = "relu"
    learn_std: bool = False
    init_std: float = 0.5

    @nn.compact
    def __call__(self, obs: jax.Array) -> tuple[jax.Array, jax.Array]:
        mean = MLP(self.hidden, self.action_size, self.activation, out_scale=0.01)(obs)
        init = jnp.log(self.init_std)
        if self.learn_std:
            log_std = self.param("log_std", nn.initializers.constant(init), (self.action_size,))
        else:
            log_std = jnp.full((self.action_size,), init)
        return mean, jnp.broadcast_to(log_std, mean.shape)


class ValueNet(nn.Module):
    """obs [..., D] -> V(s) [...]."""

    hidden: Sequence[int]
    activation: str = "relu"

    @nn.compact
    def __call__(self, obs: jax.Array) -> jax.Array:
        return MLP(self.hidden, 1, self.activation)(obs)[..., 0]


class TanhGaussianActor(nn.Module):
    """SAC's actor: obs [..., D] -> (mean [..., A], log_std [..., A]) of the pre-tanh Gaussian."""

    hidden: Sequence[int]
    action_size: int
    activation: str = "relu"
    log_std_min: float = -5.0
    log_std_max: float = 2.0

    @nn.compact
    def __call__(self, obs: jax.Array) -> tuple[jax.Array, jax.Array]:
        out = MLP(self.hidden, 2 * self.action_size, self.activation)(obs)
        mean, raw = jnp.split(out, 2, axis=-1)
        # squash log-std smoothly into its range so its gradient never dies at a hard clip
        span = self.log_std_max - self.log_std_min
        log_std = self.log_std_min + 0.5 * span * (jnp.tanh(raw) + 1.0)
        return mean, log_std


class TwinQ(nn.Module):
    """Two independent Q networks: (obs [..., D], action [..., A]) -> Q values [2, ...]."""

    hidden: Sequence[int]
    activation: str = "relu"

    @nn.compact
    def __call__(self, obs: jax.Array, action: jax.Array) -> jax.Array:
        x = jnp.concatenate([obs, action], axis=-1)
        ensemble = nn.vmap(
            MLP,
            variable_axes={"params": 0},
            split_rngs={"params": True},
            in_axes=None,
            out_axes=0,
            axis_size=2,
        )
        return ensemble(self.hidden, 1, self.activation)(x)[..., 0]
