"""The math that can be wrong, as small pure functions with shapes in their docstrings.

Time-major layout throughout: arrays of shape [T, B] hold T steps of B environments.
"""

from __future__ import annotations

import contextlib

import jax
import jax.numpy as jnp
import optax


def dot_algorithm(name: str):
    """A context in which the dots traced (and their gradients' dots) use the named
    ``jax.lax.DotAlgorithmPreset``; ``"process"`` leaves the process's default precision."""
    if name == "process":
        return contextlib.nullcontext()
    return jax.default_matmul_precision(name)


def gae(
    rewards: jax.Array,
    values: jax.Array,
    next_values: jax.Array,
    terminated: jax.Array,
    truncated: jax.Array,
    gamma: float,
    gae_lambda: float,
) -> tuple[jax.Array, jax.Array]:
    """Generalised advantage estimation that keeps truncation apart from termination.

    Args (all float32 [T, B]):
      rewards: r_t.
      values: V(s_t).
      next_values: V(s'_t), the value of the transition's real successor (its final observation
        where an episode ended), so a time-limit cut-off bootstraps from the last state.
      terminated: 1 where s'_t is terminal: no bootstrap.
      truncated: 1 where the episode was cut off after step t: bootstrap from V(s'_t), but do not
        carry the advantage back across the episode boundary.
    Returns:
      advantages [T, B] and value targets (advantages + values) [T, B].
    With gae_lambda = 1 the targets are discounted returns-to-go bootstrapped at the rollout end.
    """
    deltas = rewards + gamma * (1.0 - terminated) * next_values - values
    carry_on = 1.0 - jnp.maximum(terminated, truncated)

    def backward(adv_next, xs):
        delta, keep = xs
        adv = delta + gamma * gae_lambda * keep * adv_next
        return adv, adv

    _, advantages = jax.lax.scan(
        backward, jnp.zeros_like(rewards[0]), (deltas, carry_on), reverse=True
    )
    return advantages, advantages + values


def returns_to_go(
    rewards: jax.Array,
    next_values: jax.Array,
    terminated: jax.Array,
    truncated: jax.Array,
    gamma: float,
) -> jax.Array:
    """Discounted returns-to-go [T, B]: R_t = r_t + gamma (1 - term_t) * (R_{t+1}, or V(s'_t) where
    the episode was truncated after t or the rollout ends at t). Arguments as in ``gae``."""
    last = jnp.zeros_like(rewards).at[-1].set(1.0)
    boot = jnp.maximum(truncated, last)

    def backward(ret_next, xs):
        r, nv, term, b = xs
        ret = r + gamma * (1.0 - term) * (b * nv + (1.0 - b) * ret_next)
        return ret, ret

    _, rets = jax.lax.scan(
        backward,
        jnp.zeros_like(rewards[0]),
        (rewards, next_values, terminated, boot),
        reverse=True,
    )
    return rets


def normalize(x: jax.Array, eps: float = 1e-8) -> jax.Array:
    """x [...] standardised to zero mean and unit standard deviation over all elements."""
    return (x - x.mean()) / (x.std() + eps)


def clipped_surrogate(
    log_prob: jax.Array, old_log_prob: jax.Array, advantages: jax.Array, clip_eps: float
) -> tuple[jax.Array, jax.Array]:
    """PPO's clipped policy loss (to minimise) and the fraction of samples where the clip binds.

    log_prob, old_log_prob, advantages: [N]. Returns (scalar loss, scalar clip fraction):
    loss = -mean(min(ratio * A, clip(ratio, 1 - eps, 1 + eps) * A)).
    """
    ratio = jnp.exp(log_prob - old_log_prob)
    unclipped = ratio * advantages
    clipped = jnp.clip(ratio, 1.0 - clip_eps, 1.0 + clip_eps) * advantages
    loss = -jnp.mean(jnp.minimum(unclipped, clipped))
    clip_frac = jnp.mean((jnp.abs(ratio - 1.0) > clip_eps).astype(jnp.float32))
    return loss, clip_frac


def approx_kl(log_prob: jax.Array, old_log_prob: jax.Array) -> jax.Array:
    """Schulman's low-variance estimator of KL(old || new) from [N] log-probabilities."""
    log_ratio = log_prob - old_log_prob
    return jnp.mean(jnp.exp(log_ratio) - 1.0 - log_ratio)


def explained_variance(predictions: jax.Array, targets: jax.Array) -> jax.Array:
    """1 - Var[targets - predictions] / Var[targets] over all elements (NaN if targets are constant)."""
    var = jnp.var(targets)
    return jnp.where(var > 0, 1.0 - jnp.var(targets - predictions) / var, jnp.nan)


def soft_update(target, online, tau: float):
    """Polyak averaging: tau * online + (1 - tau) * target, leaf by leaf."""
    return optax.incremental_update(online, target, tau)


def sac_critic_target(
    rewards: jax.Array,
    terminated: jax.Array,
    next_q1: jax.Array,
    next_q2: jax.Array,
    next_log_prob: jax.Array,
    alpha: jax.Array,
    gamma: float | jax.Array,
) -> jax.Array:
    """r + gamma (1 - terminated) (min(Q1', Q2') - alpha log pi(a'|s')); all [N] -> [N]
    (gamma a scalar, or [N]: an n-step transition's gamma**steps).

    Only termination stops the bootstrap: a transition cut off by the time limit keeps its future.
    """
    soft_value = jnp.minimum(next_q1, next_q2) - alpha * next_log_prob
    return rewards + gamma * (1.0 - terminated) * soft_value


def tanh_gaussian_sample(
    mean: jax.Array, log_std: jax.Array, eps: jax.Array
) -> tuple[jax.Array, jax.Array]:
    """The reparameterised draw a = tanh(mean + exp(log_std) * eps) of a tanh-squashed diagonal
    Gaussian and its log-density: mean, log_std, eps [..., A] -> (a [..., A], log pi(a) [...]).
    log pi(a) = sum(log N(u; mean, std)) - sum(log(1 - tanh(u)^2)), the Jacobian term in the
    stable form 2 (log 2 - u - softplus(-2u))."""
    u = mean + jnp.exp(log_std) * eps
    gaussian = jnp.sum(-0.5 * jnp.square(eps) - log_std - 0.5 * jnp.log(2.0 * jnp.pi), axis=-1)
    log_det = jnp.sum(2.0 * (jnp.log(2.0) - u - jax.nn.softplus(-2.0 * u)), axis=-1)
    return jnp.tanh(u), gaussian - log_det
