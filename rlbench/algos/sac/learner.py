"""SAC's learner: its record (parameters, targets, optimiser states, temperature), its networks
and optimisers, the three losses, and the gradient steps on one minibatch. ``rlbench.algos.sac``
drives them from the replay buffer; ``benchmarks/`` profiles the same functions.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import NamedTuple

import jax
import jax.numpy as jnp
import optax
from flax import struct

from rlbench.algos.sac.config import SACConfig
from rlbench.core import ops
from rlbench.core.networks import TanhGaussianActor, TwinQ


@struct.dataclass
class SACLearner:
    """What the gradient updates change: parameters, targets, optimiser states, temperature."""

    actor_params: dict
    critic_params: dict
    target_critic_params: dict
    log_alpha: jax.Array  # []
    actor_opt: optax.OptState
    critic_opt: optax.OptState
    alpha_opt: optax.OptState


def networks(cfg: SACConfig, action_size: int) -> tuple[TanhGaussianActor, TwinQ]:
    return (
        TanhGaussianActor(cfg.actor_hidden, action_size, cfg.activation),
        TwinQ(cfg.critic_hidden, cfg.activation, layer_norm=cfg.critic_layer_norm),
    )


def optimizer(cfg: SACConfig, learning_rate: float | None = None) -> optax.GradientTransformation:
    """Adam at ``learning_rate`` (None: the config's), after global-norm clipping if enabled."""
    adam = optax.adam(cfg.learning_rate if learning_rate is None else learning_rate)
    if cfg.max_grad_norm > 0:
        return optax.chain(optax.clip_by_global_norm(cfg.max_grad_norm), adam)
    return adam


def temperature_optimizer(cfg: SACConfig) -> optax.GradientTransformation:
    """The temperature's optimiser: the same as the networks' unless alpha_learning_rate is set."""
    return optimizer(cfg, cfg.alpha_learning_rate)


@dataclass(frozen=True)
class SACSpec:
    """What a SAC program holds fixed, built once from its config (``spec``) and passed to the
    functions below: the config, the action size, the networks and the optimisers."""

    cfg: SACConfig
    action_size: int
    actor: TanhGaussianActor
    critic: TwinQ
    tx: optax.GradientTransformation  # actor and critics
    alpha_tx: optax.GradientTransformation  # the temperature


def spec(cfg: SACConfig, action_size: int) -> SACSpec:
    actor, critic = networks(cfg, action_size)
    return SACSpec(cfg, action_size, actor, critic, optimizer(cfg), temperature_optimizer(cfg))


def target_entropy(cfg: SACConfig, action_size: int) -> float:
    return -float(action_size) if cfg.target_entropy is None else cfg.target_entropy


def policy_distribution(mean: jax.Array, log_std: jax.Array):
    """tanh(N(mean, exp(log_std))) over the last axis: mean, log_std [..., A]."""
    import distrax  # imported here: it pulls in tensorflow-probability, which PPO never needs

    base = distrax.MultivariateNormalDiag(mean, jnp.exp(log_std))
    return distrax.Transformed(base, distrax.Block(distrax.Tanh(), ndims=1))


class Noise(NamedTuple):
    """Standard-normal draws [..., A] for a reparameterised action, drawn ahead (block sampling)."""

    eps: jax.Array


class Drawn(NamedTuple):
    """A policy draw already made (the shared actor pass): action [..., A], its log pi [...]."""

    action: jax.Array
    log_prob: jax.Array


def sample_from(mean: jax.Array, log_std: jax.Array, source) -> tuple[jax.Array, jax.Array]:
    """mean, log_std [..., A] of the pre-tanh Gaussian -> (action in (-1, 1) [..., A], log
    pi(action) [...]), reparameterised; ``source`` is a key, or ``Noise`` drawn ahead (the same
    distribution, in closed form)."""
    if isinstance(source, Noise):
        return ops.tanh_gaussian_sample(mean, log_std, source.eps)
    return policy_distribution(mean, log_std).sample_and_log_prob(seed=source)


def sample_action(actor, params, obs: jax.Array, source) -> tuple[jax.Array, jax.Array]:
    """obs [..., D] -> (action in (-1, 1) [..., A], log pi(action|obs) [...]) of the actor at
    ``params`` (``sample_from``)."""
    mean, log_std = actor.apply(params, obs)
    return sample_from(mean, log_std, source)


def soft_target(sp: SACSpec, target_q, learner: SACLearner, batch: dict, source) -> jax.Array:
    """The soft Bellman target [B]: reward plus the discounted smallest target Q at the actor's
    next action, less alpha times its log-probability; batch leaves [B, ...], with a
    per-transition ``discount`` [B] for n-step returns (else gamma). ``target_q(obs, action)``
    -> [K, B], the K target critics (the twin's two; one for a single-Q ablation); ``source``:
    a key or ``Noise`` for the next actions, or the next actions ``Drawn`` already."""
    if isinstance(source, Drawn):
        next_action, next_log_prob = source
    else:
        next_action, next_log_prob = sample_action(
            sp.actor, learner.actor_params, batch["next_obs"], source
        )
    next_q = target_q(batch["next_obs"], next_action)
    return ops.sac_critic_target(
        batch["reward"],
        batch["terminated"],
        next_q[0],
        next_q[-1],
        next_log_prob,
        jnp.exp(learner.log_alpha),
        batch.get("discount", sp.cfg.gamma),
    )


def critic_loss(sp: SACSpec, critic_params, learner: SACLearner, batch: dict, source) -> tuple:
    """Both critics' squared TD error against the soft target (``soft_target`` of the target
    critics); batch leaves [B, ...]. -> (loss [], mean Q [])."""
    target = soft_target(
        sp, partial(sp.critic.apply, learner.target_critic_params), learner, batch, source
    )
    q = sp.critic.apply(critic_params, batch["obs"], batch["action"])
    loss = jnp.sum(jnp.mean(jnp.square(q - jax.lax.stop_gradient(target)), axis=-1))
    return loss, q.mean()


def policy_objective(sp: SACSpec, mean, log_std, learner: SACLearner, obs: jax.Array, source):
    """E[alpha log pi(a|s) - min_i Q_i(s, a)] for a drawn from the actor's output (mean,
    log_std) [B, A] at obs [B, D], reparameterised. -> (loss [], log pi [B])."""
    action, log_prob = sample_from(mean, log_std, source)
    q = sp.critic.apply(learner.critic_params, obs, action)
    alpha = jnp.exp(learner.log_alpha)
    return jnp.mean(alpha * log_prob - jnp.min(q, axis=0)), log_prob


def actor_loss(sp: SACSpec, actor_params, learner: SACLearner, obs: jax.Array, source):
    """``policy_objective`` of the actor at ``actor_params`` on obs [B, D]. -> (loss [], log pi [B])."""
    mean, log_std = sp.actor.apply(actor_params, obs)
    return policy_objective(sp, mean, log_std, learner, obs, source)


def alpha_loss(log_alpha: jax.Array, log_prob: jax.Array, target: float) -> jax.Array:
    """L(alpha) = E[-alpha (log pi + H_target)]; lowers alpha when entropy is above target."""
    return jnp.mean(-jnp.exp(log_alpha) * jax.lax.stop_gradient(log_prob + target))


def critic_step(sp: SACSpec, learner: SACLearner, batch: dict, source):
    """One Adam step of both critics (``source``: a key, ``Noise`` or ``Drawn`` next actions).
    -> (learner, {critic_loss, q_mean})."""
    (loss, q_mean), grads = jax.value_and_grad(partial(critic_loss, sp), has_aux=True)(
        learner.critic_params, learner, batch, source
    )
    updates, opt = sp.tx.update(grads, learner.critic_opt, learner.critic_params)
    params = optax.apply_updates(learner.critic_params, updates)
    return learner.replace(critic_params=params, critic_opt=opt), {
        "critic_loss": loss,
        "q_mean": q_mean,
    }


def actor_step(sp: SACSpec, learner: SACLearner, obs: jax.Array, source):
    """One Adam step of the actor against the (already updated) critics (``source``: a key or
    ``Noise``). -> (learner, log pi of the batch [B] for the temperature, {actor_loss})."""
    (loss, log_prob), grads = jax.value_and_grad(partial(actor_loss, sp), has_aux=True)(
        learner.actor_params, learner, obs, source
    )
    return _actor_adam(sp, learner, grads), log_prob, {"actor_loss": loss}


def _actor_adam(sp: SACSpec, learner: SACLearner, grads) -> SACLearner:
    updates, opt = sp.tx.update(grads, learner.actor_opt, learner.actor_params)
    params = optax.apply_updates(learner.actor_params, updates)
    return learner.replace(actor_params=params, actor_opt=opt)


def temperature_step(sp: SACSpec, learner: SACLearner, log_prob: jax.Array):
    """One Adam step of log alpha toward the target entropy (none unless autotune_alpha).
    -> (learner, {alpha_loss, alpha, entropy})."""
    target = target_entropy(sp.cfg, sp.action_size)
    log_alpha, opt = learner.log_alpha, learner.alpha_opt
    loss = alpha_loss(log_alpha, log_prob, target)
    if sp.cfg.autotune_alpha:
        grad = jax.grad(alpha_loss)(log_alpha, log_prob, target)
        updates, opt = sp.alpha_tx.update(grad, opt, log_alpha)
        log_alpha = optax.apply_updates(log_alpha, updates)
    metrics = {"alpha_loss": loss, "alpha": jnp.exp(log_alpha), "entropy": -log_prob.mean()}
    return learner.replace(log_alpha=log_alpha, alpha_opt=opt), metrics


def target_step(sp: SACSpec, learner: SACLearner) -> SACLearner:
    """The target critics moved ``tau`` of the way toward the online ones (Polyak averaging)."""
    return learner.replace(
        target_critic_params=ops.soft_update(
            learner.target_critic_params, learner.critic_params, sp.cfg.tau
        )
    )


def learn(sp: SACSpec, learner: SACLearner, batch: dict, next_src, src):
    """Critics, actor, temperature, then the targets, on one minibatch (leaves [B, ...]).
    -> (learner, metrics of scalars)."""
    if sp.cfg.shared_actor_pass:
        return learn_shared(sp, learner, batch, next_src, src)
    learner, c_m = critic_step(sp, learner, batch, next_src)
    learner, log_prob, a_m = actor_step(sp, learner, batch["obs"], src)
    learner, t_m = temperature_step(sp, learner, log_prob)
    return target_step(sp, learner), {**c_m, **a_m, **t_m}


def learn_shared(sp: SACSpec, learner: SACLearner, batch: dict, next_src, src):
    """``learn`` with one actor pass instead of two. The critics' step leaves the actor as it
    was, so the next actions of their target and the actions of the actor's own step come from
    one forward pass over [next_obs; obs] [2B, D], and the actor's gradient is pulled back
    through that pass (zero cotangent on the next-observation half): the same arithmetic, one
    chain of the actor's dots fewer per update. -> (learner, metrics of scalars)."""
    b = batch["obs"].shape[0]
    both = jnp.concatenate([batch["next_obs"], batch["obs"]], axis=0)
    (mean, log_std), pullback = jax.vjp(
        lambda params: sp.actor.apply(params, both), learner.actor_params
    )
    drawn = Drawn(*sample_from(mean[:b], log_std[:b], next_src))
    learner, c_m = critic_step(sp, learner, batch, drawn)
    objective = partial(policy_objective, sp, learner=learner, obs=batch["obs"], source=src)
    (loss, log_prob), heads = jax.value_and_grad(objective, argnums=(0, 1), has_aux=True)(
        mean[b:], log_std[b:]
    )
    (grads,) = pullback(tuple(jnp.concatenate([jnp.zeros_like(g), g]) for g in heads))
    learner = _actor_adam(sp, learner, grads)
    learner, t_m = temperature_step(sp, learner, log_prob)
    return target_step(sp, learner), {**c_m, "actor_loss": loss, **t_m}
