"""PPO, both of the study's variants, as pure functions of one state record.

``rlbench.training.make_train(ppo, cfg, env)(key) -> (state, metrics)`` runs a whole training of
one seed; seeds are added from outside with ``jax.vmap`` (see ``rlbench.core.parallel``). ``env`` is
a ``TrainEnv``.
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
import optax

from rlbench import training
from rlbench.algos.ppo.config import PPOConfig
from rlbench.algos.ppo.parts import (
    PPOSpec,
    PPOState,
    Transition,
    gaussian_entropy,
    gaussian_log_prob,
    learning_rate_schedule,
    spec,
)
from rlbench.core import ops
from rlbench.core.normalize import RunningStats, apply_stats, init_stats, update_stats
from rlbench.envs import TrainEnv
from rlbench.training import episode_stats


def init(cfg: PPOConfig, env: TrainEnv, key: jax.Array) -> PPOState:
    key, actor_key, critic_key, env_key = jax.random.split(key, 4)
    sp = spec(cfg, env.action_size)
    dummy = jnp.zeros((env.observation_size,))
    params = {"actor": sp.actor.init(actor_key, dummy), "critic": sp.critic.init(critic_key, dummy)}
    env_state = jax.vmap(env.reset)(jax.random.split(env_key, cfg.num_envs))
    if cfg.stagger_starts:  # a key folded from env_key: the reset keys stay those of a plain run
        env_state = stagger(env_state, jax.random.fold_in(env_key, 1), env.episode_length)
    return PPOState(
        params=params,
        opt_state=sp.tx.init(params),
        obs_stats=init_stats(env.observation_size),
        return_stats=init_stats(1),
        discounted_return=jnp.zeros(cfg.num_envs),
        env_state=env_state,
        key=key,
        env_steps=jnp.zeros((), jnp.int32),
        episodes=jnp.zeros((), jnp.int32),
        diverged=jnp.zeros((), bool),
    )


def stagger(env_state, key: jax.Array, limit: int):
    """[E] environment states -> the same, each one's step counter at a uniform draw from
    0 .. limit - 1, so that its first episode is truncated after limit - counter steps."""
    count = env_state.episode_length.shape[0]
    start = jax.random.randint(key, (count,), 0, limit, dtype=env_state.episode_length.dtype)
    return env_state.replace(episode_length=start)


def batch_advantages(cfg: PPOConfig, advantages: jax.Array) -> jax.Array:
    """[T, E] advantages, normalised over the whole rollout where ``advantage_norm_over`` is
    ``batch`` (the loss then leaves them as they are); otherwise unchanged."""
    if cfg.normalize_advantages and cfg.advantage_norm_over == "batch":
        return ops.normalize(advantages)
    return advantages


def input_stats(cfg: PPOConfig, state: PPOState) -> RunningStats | None:
    """The observation statistics the networks see their inputs through (None: raw inputs)."""
    return state.obs_stats if cfg.normalize_obs else None


def bootstrap_values(sp: PPOSpec, state: PPOState, traj: Transition) -> jax.Array:
    """[T, E] values of each step's next observation (the final one where an episode ended),
    which the advantages bootstrap from."""
    obs = apply_stats(input_stats(sp.cfg, state), traj.final_obs)
    return sp.critic.apply(state.params["critic"], obs)


def flat_batch(cfg: PPOConfig, traj: Transition, advantages: jax.Array, targets: jax.Array) -> dict:
    """A rollout [T, E, ...] with its [T, E] advantages and targets as the flat learning batch:
    leaves [T * E, ...] (obs, action, log_prob, advantage, target)."""
    flat = lambda x: x.reshape((cfg.batch_size,) + x.shape[2:])
    return {
        "obs": flat(traj.obs),
        "action": flat(traj.action),
        "log_prob": flat(traj.log_prob),
        "advantage": flat(advantages),
        "target": flat(targets),
    }


def normalize_reward(
    gamma: float, stats: RunningStats, discounted: jax.Array, reward: jax.Array, done: jax.Array
) -> tuple[jax.Array, RunningStats, jax.Array]:
    """One step of reward normalisation for E environments: fold the reward into each running
    discounted return, fold those into the statistics, divide the reward by their std and clip
    to +-10; returns restart where an episode ended (done, after this step's reward).
    reward, done, discounted: [E]. -> (scaled reward [E], stats, discounted [E])."""
    discounted = discounted * gamma + reward
    stats = update_stats(stats, discounted[:, None])
    scaled = jnp.clip(reward / jnp.sqrt(stats.var[0] + 1e-8), -10.0, 10.0)
    return scaled, stats, jnp.where(done, 0.0, discounted)


def rollout(sp: PPOSpec, env: TrainEnv, state: PPOState) -> tuple[PPOState, Transition]:
    """Collect ``rollout_steps`` steps from each of ``num_envs`` environments: leaves [T, E, ...]."""
    cfg, actor, critic = sp.cfg, sp.actor, sp.critic
    stats = input_stats(cfg, state)

    def one_step(carry, _):
        ts, key, ret_stats, discounted = carry
        key, act_key = jax.random.split(key)
        obs = apply_stats(stats, ts.obs)
        mean, log_std = actor.apply(state.params["actor"], obs)
        action = mean + jnp.exp(log_std) * jax.random.normal(act_key, mean.shape)
        log_prob = gaussian_log_prob(action, mean, log_std)
        value = critic.apply(state.params["critic"], obs)
        nxt = jax.vmap(env.step)(ts, jnp.clip(action, -1.0, 1.0))
        reward = nxt.reward * cfg.reward_scale
        if cfg.normalize_reward:
            reward, ret_stats, discounted = normalize_reward(
                cfg.gamma, ret_stats, discounted, reward, nxt.done > 0
            )
        tr = Transition(
            ts.obs,
            action,
            log_prob,
            value,
            reward,
            nxt.terminated,
            nxt.truncated,
            nxt.final_obs,
            nxt.done_return,
            nxt.done_length,
        )
        return (nxt, key, ret_stats, discounted), tr

    carry = (state.env_state, state.key, state.return_stats, state.discounted_return)
    (ts, key, ret_stats, discounted), traj = jax.lax.scan(
        one_step, carry, None, length=cfg.rollout_steps
    )
    return state.replace(
        env_state=ts, key=key, return_stats=ret_stats, discounted_return=discounted
    ), traj


def advantages_and_targets(
    cfg: PPOConfig, traj: Transition, next_values: jax.Array
) -> tuple[jax.Array, jax.Array]:
    """[T, E] advantages and value targets for either variant."""
    if cfg.variant == "gae":
        return ops.gae(
            traj.reward,
            traj.value,
            next_values,
            traj.terminated,
            traj.truncated,
            cfg.gamma,
            cfg.gae_lambda,
        )
    returns = ops.returns_to_go(
        traj.reward, next_values, traj.terminated, traj.truncated, cfg.gamma
    )
    return returns - traj.value, returns


def loss(sp: PPOSpec, params: dict, batch: dict, stats) -> tuple:
    """Total loss L = L_clip + c1 L_VF - c2 S on a minibatch (leaves [N, ...]), with diagnostics."""
    cfg, actor, critic = sp.cfg, sp.actor, sp.critic
    obs = apply_stats(stats, batch["obs"])
    mean, log_std = actor.apply(params["actor"], obs)
    log_prob = gaussian_log_prob(batch["action"], mean, log_std)
    adv = batch["advantage"]
    if cfg.normalize_advantages and cfg.advantage_norm_over == "minibatch":
        adv = ops.normalize(adv)
    policy_loss, clip_frac = ops.clipped_surrogate(log_prob, batch["log_prob"], adv, cfg.clip_eps)
    value = critic.apply(params["critic"], obs)
    value_loss = jnp.mean(jnp.square(value - batch["target"]))
    entropy = gaussian_entropy(log_std).mean()
    total = policy_loss + cfg.vf_coef * value_loss - cfg.ent_coef * entropy
    diag = {
        "policy_loss": policy_loss,
        "value_loss": value_loss,
        "entropy": entropy,
        "approx_kl": ops.approx_kl(log_prob, batch["log_prob"]),
        "clip_frac": clip_frac,
    }
    return total, diag


def learn(sp: PPOSpec, state: PPOState, batch: dict) -> tuple[PPOState, dict]:
    """num_epochs passes of num_minibatches Adam steps over a flat batch (leaves [T * E, ...])."""
    cfg, tx = sp.cfg, sp.tx
    stats = input_stats(cfg, state)
    grad_fn = jax.value_and_grad(partial(loss, sp), has_aux=True)

    def minibatch_step(carry, mb):
        params, opt_state = carry
        (_, diag), grads = grad_fn(params, mb, stats)
        updates, opt_state = tx.update(grads, opt_state, params)
        return (optax.apply_updates(params, updates), opt_state), diag

    def epoch(carry, key):
        perm = jax.random.permutation(key, cfg.batch_size)
        shaped = jax.tree.map(
            lambda x: x[perm].reshape((cfg.num_minibatches, cfg.minibatch_size) + x.shape[1:]),
            batch,
        )
        return jax.lax.scan(minibatch_step, carry, shaped)

    key, perm_key = jax.random.split(state.key)
    (params, opt_state), diags = jax.lax.scan(
        epoch, (state.params, state.opt_state), jax.random.split(perm_key, cfg.num_epochs)
    )
    return state.replace(params=params, opt_state=opt_state, key=key), jax.tree.map(jnp.mean, diags)


def update(cfg: PPOConfig, env: TrainEnv, state: PPOState, iteration=None) -> tuple[PPOState, dict]:
    """One iteration: rollout, advantages, learning, statistics. Metrics are scalars."""
    sp = spec(cfg, env.action_size)
    state, traj = rollout(sp, env, state)
    advantages, targets = advantages_and_targets(cfg, traj, bootstrap_values(sp, state, traj))
    batch = flat_batch(cfg, traj, batch_advantages(cfg, advantages), targets)
    new_state, diag = learn(sp, state, batch)
    if cfg.normalize_obs:
        new_state = new_state.replace(obs_stats=update_stats(state.obs_stats, batch["obs"]))

    ep = episode_stats(traj.done, traj.done_return, traj.done_length)
    finite = training.all_finite(new_state.params) & training.all_finite(diag)
    opt_count = cfg.num_epochs * cfg.num_minibatches * (state.env_steps // cfg.batch_size)
    new_state = new_state.replace(
        env_steps=state.env_steps + cfg.batch_size,
        episodes=state.episodes + ep["episodes_in_iter"].astype(jnp.int32),
        diverged=state.diverged | ~finite,
    )
    metrics = {
        "env_steps": new_state.env_steps,
        "episodes": new_state.episodes,
        **ep,
        **diag,
        "explained_variance": ops.explained_variance(
            traj.value.reshape(cfg.batch_size), batch["target"]
        ),
        "learning_rate": learning_rate_schedule(cfg)(opt_count),
        "diverged": new_state.diverged,
    }
    return new_state, metrics


def policy_of(state: PPOState) -> dict:
    """What acting needs and nothing more (the run's small ``policy.msgpack``)."""
    return {"actor": state.params["actor"], "obs_stats": state.obs_stats}


def act_policy(cfg: PPOConfig, action_size: int, policy: dict, obs: jax.Array):
    """The policy's mean action, clipped to the bounds: obs [N, D] -> [N, A]."""
    actor = spec(cfg, action_size).actor
    stats = policy["obs_stats"] if cfg.normalize_obs else None
    mean, _ = actor.apply(policy["actor"], apply_stats(stats, obs))
    return jnp.clip(mean, -1.0, 1.0)


def memory_bytes(cfg: PPOConfig, env: TrainEnv) -> int:
    """Device bytes one seed needs: its state (parameters, Adam moments, environments; from
    ``jax.eval_shape`` of ``init``) and, three times over, one rollout's ``Transition`` (the
    trajectory, the flat batch, an epoch's shuffled copy): per step and environment, obs and
    final_obs [D], action [A] and seven scalars, float32."""
    state = jax.eval_shape(partial(init, cfg, env), jax.random.PRNGKey(0))
    per_step = 2 * env.observation_size + env.action_size + 7
    return training.tree_bytes(state) + 3 * cfg.batch_size * per_step * 4


def first_learning_iteration(cfg: PPOConfig) -> int:
    """The first logged iteration that learns: PPO learns from its first rollout."""
    return 0
