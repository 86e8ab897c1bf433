"""SAC with twin critics, Polyak-averaged target critics and automatic temperature.

One logged iteration is ``log_every`` environment steps per seed: each vectorised step of the
``num_envs`` environments is followed by ``updates_per_step`` gradient updates. The first
``warmup_steps`` use uniform random actions and make no updates. Everything, the replay buffer
included, lives inside the jitted scan; seeds are added from outside with ``jax.vmap``.
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
import optax
from flax import struct

from rlbench import ops, training
from rlbench.buffer import ReplayBuffer, init_buffer, insert, sample
from rlbench.config import SACConfig
from rlbench.envs import TimeStep, TrainEnv
from rlbench.networks import TanhGaussianActor, TwinQ
from rlbench.training import episode_stats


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


@struct.dataclass
class SACState:
    """Everything one seed's SAC carries between steps: the learner beside the replay buffer, the
    environments, the seed's key (which acting and learning draw from in turn) and counters."""

    learner: SACLearner
    buffer: ReplayBuffer
    env_state: TimeStep  # leaves [num_envs, ...]
    key: jax.Array
    env_steps: jax.Array  # [] int32
    episodes: jax.Array  # [] int32
    diverged: jax.Array  # [] bool


def networks(cfg: SACConfig, action_size: int) -> tuple[TanhGaussianActor, TwinQ]:
    return (
        TanhGaussianActor(cfg.actor_hidden, action_size, cfg.activation),
        TwinQ(cfg.critic_hidden, cfg.activation),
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


def target_entropy(cfg: SACConfig, action_size: int) -> float:
    return -float(action_size) if cfg.target_entropy is None else cfg.target_entropy


def policy_distribution(mean: jax.Array, log_std: jax.Array):
    """tanh(N(mean, exp(log_std))) over the last axis: mean, log_std [..., A]."""
    import distrax  # imported here: it pulls in tensorflow-probability, which PPO never needs

    base = distrax.MultivariateNormalDiag(mean, jnp.exp(log_std))
    return distrax.Transformed(base, distrax.Block(distrax.Tanh(), ndims=1))


def sample_action(actor, params, obs: jax.Array, key: jax.Array) -> tuple[jax.Array, jax.Array]:
    """obs [..., D] -> (action in (-1, 1) [..., A], log pi(action|obs) [...]), reparameterised."""
    mean, log_std = actor.apply(params, obs)
    return policy_distribution(mean, log_std).sample_and_log_prob(seed=key)


def transition_row(ts: TimeStep, nxt: TimeStep, action: jax.Array, reward: jax.Array) -> dict:
    """One vectorised step as the buffer stores it: leaves [num_envs, ...]."""
    return {
        "obs": ts.obs,
        "action": action,
        "reward": reward,
        "next_obs": nxt.final_obs,
        "terminated": nxt.terminated,
    }


def shaped_reward(cfg: SACConfig, nxt: TimeStep) -> jax.Array:
    """The learner's reward: the environment's, optionally with the study's height shaping
    (+1 where the observation's torso z, obs[0], is >= 0, else -2), times reward_scale."""
    reward = nxt.reward
    if cfg.modified_reward:
        reward = reward + jnp.where(nxt.final_obs[..., 0] < 0.0, -2.0, 1.0)
    return reward * cfg.reward_scale


def init(cfg: SACConfig, env: TrainEnv, key: jax.Array) -> SACState:
    key, actor_key, critic_key, env_key = jax.random.split(key, 4)
    actor, critic = networks(cfg, env.action_size)
    obs = jnp.zeros((env.observation_size,))
    act = jnp.zeros((env.action_size,))
    actor_params = actor.init(actor_key, obs)
    critic_params = critic.init(critic_key, obs, act)
    env_state = jax.vmap(env.reset)(jax.random.split(env_key, cfg.num_envs))
    example = transition_row(
        env_state, env_state, jnp.zeros((cfg.num_envs, env.action_size)), env_state.reward
    )
    log_alpha = jnp.log(jnp.float32(cfg.init_alpha))
    tx = optimizer(cfg)
    learner = SACLearner(
        actor_params=actor_params,
        critic_params=critic_params,
        target_critic_params=critic_params,
        log_alpha=log_alpha,
        actor_opt=tx.init(actor_params),
        critic_opt=tx.init(critic_params),
        alpha_opt=temperature_optimizer(cfg).init(log_alpha),
    )
    return SACState(
        learner=learner,
        buffer=init_buffer(cfg.capacity_rows, example),
        env_state=env_state,
        key=key,
        env_steps=jnp.zeros((), jnp.int32),
        episodes=jnp.zeros((), jnp.int32),
        diverged=jnp.zeros((), bool),
    )


def critic_loss(cfg, action_size, critic_params, learner: SACLearner, batch: dict, key) -> tuple:
    """Both critics' squared TD error against the soft target (target critics, the actor's next
    action and its entropy bonus); batch leaves [B, ...]. -> (loss [], mean Q [])."""
    actor, critic = networks(cfg, action_size)
    next_action, next_log_prob = sample_action(actor, learner.actor_params, batch["next_obs"], key)
    next_q = critic.apply(learner.target_critic_params, batch["next_obs"], next_action)
    target = ops.sac_critic_target(
        batch["reward"],
        batch["terminated"],
        next_q[0],
        next_q[1],
        next_log_prob,
        jnp.exp(learner.log_alpha),
        cfg.gamma,
    )
    q = critic.apply(critic_params, batch["obs"], batch["action"])
    loss = jnp.sum(jnp.mean(jnp.square(q - jax.lax.stop_gradient(target)), axis=-1))
    return loss, q.mean()


def actor_loss(cfg, action_size, actor_params, learner: SACLearner, obs: jax.Array, key) -> tuple:
    """E[alpha log pi(a|s) - min_i Q_i(s, a)] with a reparameterised; obs [B, D].
    -> (loss [], log pi [B])."""
    actor, critic = networks(cfg, action_size)
    action, log_prob = sample_action(actor, actor_params, obs, key)
    q = critic.apply(learner.critic_params, obs, action)
    alpha = jnp.exp(learner.log_alpha)
    return jnp.mean(alpha * log_prob - jnp.min(q, axis=0)), log_prob


def alpha_loss(log_alpha: jax.Array, log_prob: jax.Array, target: float) -> jax.Array:
    """L(alpha) = E[-alpha (log pi + H_target)]; lowers alpha when entropy is above target."""
    return jnp.mean(-jnp.exp(log_alpha) * jax.lax.stop_gradient(log_prob + target))


def critic_step(cfg: SACConfig, action_size: int, learner: SACLearner, batch: dict, key):
    """One Adam step of both critics. -> (learner, {critic_loss, q_mean})."""
    (loss, q_mean), grads = jax.value_and_grad(
        partial(critic_loss, cfg, action_size), has_aux=True
    )(learner.critic_params, learner, batch, key)
    updates, opt = optimizer(cfg).update(grads, learner.critic_opt, learner.critic_params)
    params = optax.apply_updates(learner.critic_params, updates)
    return learner.replace(critic_params=params, critic_opt=opt), {
        "critic_loss": loss,
        "q_mean": q_mean,
    }


def actor_step(cfg: SACConfig, action_size: int, learner: SACLearner, obs: jax.Array, key):
    """One Adam step of the actor against the (already updated) critics.
    -> (learner, log pi of the batch [B] for the temperature, {actor_loss})."""
    (loss, log_prob), grads = jax.value_and_grad(
        partial(actor_loss, cfg, action_size), has_aux=True
    )(learner.actor_params, learner, obs, key)
    updates, opt = optimizer(cfg).update(grads, learner.actor_opt, learner.actor_params)
    params = optax.apply_updates(learner.actor_params, updates)
    return learner.replace(actor_params=params, actor_opt=opt), log_prob, {"actor_loss": loss}


def temperature_step(cfg: SACConfig, action_size: int, learner: SACLearner, log_prob: jax.Array):
    """One Adam step of log alpha toward the target entropy (none unless autotune_alpha).
    -> (learner, {alpha_loss, alpha, entropy})."""
    target = target_entropy(cfg, action_size)
    log_alpha, opt = learner.log_alpha, learner.alpha_opt
    loss = alpha_loss(log_alpha, log_prob, target)
    if cfg.autotune_alpha:
        grad = jax.grad(alpha_loss)(log_alpha, log_prob, target)
        updates, opt = temperature_optimizer(cfg).update(grad, opt, log_alpha)
        log_alpha = optax.apply_updates(log_alpha, updates)
    metrics = {"alpha_loss": loss, "alpha": jnp.exp(log_alpha), "entropy": -log_prob.mean()}
    return learner.replace(log_alpha=log_alpha, alpha_opt=opt), metrics


def gradient_update(cfg: SACConfig, action_size: int, buffer: ReplayBuffer, carry, _=None):
    """One SAC update on a fresh minibatch of ``buffer``: critics, actor, temperature, targets.
    carry = (learner, key) -> ((learner, key), metrics of scalars)."""
    learner, key = carry
    key, sample_key, critic_key, actor_key = jax.random.split(key, 4)
    batch = sample(buffer, sample_key, cfg.batch_size)
    learner, c_m = critic_step(cfg, action_size, learner, batch, critic_key)
    learner, log_prob, a_m = actor_step(cfg, action_size, learner, batch["obs"], actor_key)
    learner, t_m = temperature_step(cfg, action_size, learner, log_prob)
    learner = learner.replace(
        target_critic_params=ops.soft_update(
            learner.target_critic_params, learner.critic_params, cfg.tau
        )
    )
    return (learner, key), {**c_m, **a_m, **t_m}


def env_step(cfg: SACConfig, env: TrainEnv, state: SACState, random_actions):
    """Step every environment once and store the transitions; returns (state, ended-episode info).

    random_actions: a Python bool, or a traced [] bool (the warm-up decided inside the program;
    both actions are drawn from the same key, so either choice matches the static one)."""
    actor, _ = networks(cfg, env.action_size)
    key, act_key = jax.random.split(state.key)
    ts = state.env_state

    def uniform():
        return jax.random.uniform(act_key, (cfg.num_envs, env.action_size), minval=-1, maxval=1)

    def policy():
        return sample_action(actor, state.learner.actor_params, ts.obs, act_key)[0]

    if isinstance(random_actions, bool):
        action = uniform() if random_actions else policy()
    else:
        action = jnp.where(random_actions, uniform(), policy())
    nxt = jax.vmap(env.step)(ts, action)
    buffer = insert(state.buffer, transition_row(ts, nxt, action, shaped_reward(cfg, nxt)))
    state = state.replace(
        buffer=buffer, env_state=nxt, key=key, env_steps=state.env_steps + cfg.num_envs
    )
    return state, (nxt.done, nxt.done_return, nxt.done_length)


def keep_if(learning: jax.Array, new, old):
    """``new`` where ``learning`` ([] bool), else ``old``, leaf by leaf (same trees)."""
    return jax.tree.map(lambda n, o: jnp.where(learning, n, o), new, old)


def _iteration(cfg: SACConfig, env: TrainEnv, learning: jax.Array, state: SACState):
    """One logged iteration, warm-up or learning as ``learning`` ([] bool) says. One program
    serves both: the warm-up's updates are computed and discarded (``keep_if`` on the learner
    and its key; the replay buffer never passes through the select), which costs
    warmup_steps x updates_per_step / num_envs updates per seed (0.5% to 0.7% of the study
    presets' 1M) and saves the second copy of the MJX step a ``lax.cond`` between two iteration
    bodies compiled. A per-step ``lax.cond`` around the updates instead made XLA copy the 1M-row
    buffer every step on the CPU (docs/performance.md)."""

    def vec_step(state, _):
        state, ended = env_step(cfg, env, state, random_actions=~learning)
        new, m = jax.lax.scan(
            partial(gradient_update, cfg, env.action_size, state.buffer),
            (state.learner, state.key),
            None,
            length=cfg.updates_per_step,
        )
        learner, key = keep_if(learning, new, (state.learner, state.key))
        state = state.replace(learner=learner, key=key)
        # the warm-up logs no losses, and the temperature it starts from
        alpha = jnp.exp(learner.log_alpha)
        m = {
            k: jnp.where(learning, jnp.mean(v), alpha if k == "alpha" else jnp.nan)
            for k, v in m.items()
        }
        return state, (ended, m)

    state, ((done, ret, length), m) = jax.lax.scan(
        vec_step, state, None, length=cfg.env_steps_per_iter_per_env
    )
    return state, done, ret, length, jax.tree.map(jnp.mean, m)


def update(cfg: SACConfig, env: TrainEnv, state: SACState, iteration) -> tuple[SACState, dict]:
    """One logged iteration (log_every environment steps per seed); ``iteration`` (the scan's
    index) below ``warmup_iterations`` is warm-up."""
    # an array even for a Python int (then ~ is a logical not, never -1 or -2)
    learning = jnp.asarray(iteration) >= cfg.warmup_iterations
    state, done, ret, length, learn_m = _iteration(cfg, env, learning, state)
    ep = episode_stats(done, ret, length)
    learner = state.learner
    finite = training.all_finite((learner.actor_params, learner.critic_params, learner.log_alpha))
    state = state.replace(
        episodes=state.episodes + ep["episodes_in_iter"].astype(jnp.int32),
        diverged=state.diverged | ~finite,
    )
    metrics = {
        "env_steps": state.env_steps,
        "episodes": state.episodes,
        **ep,
        **learn_m,
        "buffer_size": state.buffer.size * cfg.num_envs,
        "diverged": state.diverged,
    }
    return state, metrics


def policy_of(state: SACState) -> dict:
    """What acting needs and nothing more (the run's small ``policy.msgpack``; no buffer)."""
    return {"actor": state.learner.actor_params}


def act_policy(cfg: SACConfig, action_size: int, policy: dict, obs: jax.Array):
    """tanh of the policy mean: obs [N, D] -> [N, A]."""
    actor, _ = networks(cfg, action_size)
    mean, _ = actor.apply(policy["actor"], obs)
    return jnp.tanh(mean)


def memory_bytes(cfg: SACConfig, env: TrainEnv) -> int:
    """Device bytes one seed needs: its whole state (replay buffer, networks, targets, Adam
    moments, environments) from ``jax.eval_shape`` of ``init``, plus a minibatch's activations."""
    state = jax.eval_shape(partial(init, cfg, env), jax.random.PRNGKey(0))
    widths = max((*cfg.actor_hidden, *cfg.critic_hidden))
    return training.tree_bytes(state) + 8 * cfg.batch_size * widths * 4
