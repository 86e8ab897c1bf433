"""Actor and critic networks (flax.linen), plain MLPs as in the study unless configured otherwise."""

from __future__ import annotations

from collections.abc import Sequence

import flax.linen as nn
import jax
import jax.numpy as jnp

ACTIVATIONS = {"relu": nn.relu, "tanh": nn.tanh, "elu": nn.elu, "silu": nn.silu}


@jax.custom_batching.custom_vmap
def _orthonormal(a: jax.Array) -> jax.Array:
    """[m, n] with m >= n -> Q [m, n] with orthonormal columns, signs fixed by R's diagonal."""
    q, r = jnp.linalg.qr(a)
    return q * jnp.sign(jnp.diagonal(r))


@_orthonormal.def_vmap
def _orthonormal_batched(axis_size, in_batched, a):
    # A batched QR (seeds under vmap, or the twin critics' ensemble) runs on CPU as LAPACK calls
    # that jaxlib spreads over the intra-op thread pool and then waits for from inside that pool;
    # on a 2-core machine this deadlocks (measured: jaxlib 0.10.2, 5 vmapped seeds, hangs within
    # a few calls). One matrix at a time never waits on the pool; it is an init-time cost only.
    return jax.lax.map(_orthonormal, a), True


def orthogonal(scale: float = 1.0):
    """Orthogonal initialiser for 2-D kernels [fan_in, fan_out] (Saxe et al. 2014): the same draw
    and the same matrix as ``jax.nn.initializers.orthogonal(scale)``, but safe to vmap."""

    def init(key, shape, dtype=jnp.float32):
        if len(shape) != 2:
            raise ValueError(f"orthogonal init expects a 2-D kernel shape, got {shape}")
        rows, cols = shape
        tall = (rows, cols) if rows >= cols else (cols, rows)
        q = _orthonormal(jax.random.normal(key, tall, dtype))
        return scale * (q if rows >= cols else q.T)

    return init


class MLP(nn.Module):
    """[..., D] -> [..., out]: hidden layers with the activation, a linear output layer.
    ``layer_norm``: each hidden layer's pre-activations are layer-normalised (with a learned scale
    and offset) before the activation."""

    hidden: Sequence[int]
    out: int
    activation: str = "relu"
    out_scale: float = 1.0
    layer_norm: bool = False

    @nn.compact
    def __call__(self, x: jax.Array) -> jax.Array:
        act = ACTIVATIONS[self.activation]
        for width in self.hidden:
            x = nn.Dense(width, kernel_init=orthogonal(jnp.sqrt(2.0)))(x)
            if self.layer_norm:
                x = nn.LayerNorm()(x)
            x = act(x)
        return nn.Dense(self.out, kernel_init=orthogonal(self.out_scale))(x)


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
    """Independent Q networks (two: SAC's twin critics): (obs [..., D], action [..., A]) ->
    Q values [num, ...]. ``num=1`` is the single-critic ablation the profiler measures;
    ``layer_norm`` normalises each hidden layer (MLP)."""

    hidden: Sequence[int]
    activation: str = "relu"
    num: int = 2
    layer_norm: bool = False

    @nn.compact
    def __call__(self, obs: jax.Array, action: jax.Array) -> jax.Array:
        x = jnp.concatenate([obs, action], axis=-1)
        ensemble = nn.vmap(
            MLP,
            variable_axes={"params": 0},
            split_rngs={"params": True},
            in_axes=None,
            out_axes=0,
            axis_size=self.num,
        )
        return ensemble(self.hidden, 1, self.activation, layer_norm=self.layer_norm)(x)[..., 0]
