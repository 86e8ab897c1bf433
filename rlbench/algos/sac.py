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
from rlbench.buffer import ReplayBuffer, bytes_per_seed, init_buffer, insert, sample
from rlbench.config import SACConfig
from rlbench.envs import TimeStep, TrainEnv
from rlbench.networks import TanhGaussianActor, TwinQ
from rlbench.training import episode_stats


@struct.dataclass
class SACState:
    """Everything one seed's SAC carries between steps."""

    actor_params: dict
    critic_params: dict
    target_critic_params: dict
    log_alpha: jax.Array  # []
    actor_opt: optax.OptState
    critic_opt: optax.OptState
    alpha_opt: optax.OptState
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


def optimizer(cfg: SACConfig, learning_rate: float = 0.0) -> optax.GradientTransformation:
    """Adam at ``learning_rate`` (0: the config's), after global-norm clipping if enabled."""
    adam = optax.adam(learning_rate or cfg.learning_rate)
    if cfg.max_grad_norm > 0:
        return optax.chain(optax.clip_by_global_norm(cfg.max_grad_norm), adam)
    return adam


def temperature_optimizer(cfg: SACConfig) -> optax.GradientTransformation:
    """The temperature's optimiser: the same as the networks' unless alpha_learning_rate is set."""
    return optimizer(cfg, cfg.alpha_learning_rate)


def target_entropy(cfg: SACConfig, action_size: int) -> float:
    return cfg.target_entropy if cfg.target_entropy != 0 else -float(action_size)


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
    return SACState(
        actor_params=actor_params,
        critic_params=critic_params,
        target_critic_params=critic_params,
        log_alpha=log_alpha,
        actor_opt=tx.init(actor_params),
        critic_opt=tx.init(critic_params),
        alpha_opt=temperature_optimizer(cfg).init(log_alpha),
        buffer=init_buffer(cfg.capacity_rows, example),
        env_state=env_state,
        key=key,
        env_steps=jnp.zeros((), jnp.int32),
        episodes=jnp.zeros((), jnp.int32),
        diverged=jnp.zeros((), bool),
    )


def critic_loss(cfg, action_size, critic_params, state: SACState, batch: dict, key) -> tuple:
    actor, critic = networks(cfg, action_size)
    next_action, next_log_prob = sample_action(actor, state.actor_params, batch["next_obs"], key)
    next_q = critic.apply(state.target_critic_params, batch["next_obs"], next_action)
    target = ops.sac_critic_target(
        batch["reward"],
        batch["terminated"],
        next_q[0],
        next_q[1],
        next_log_prob,
        jnp.exp(state.log_alpha),
        cfg.gamma,
    )
    q = critic.apply(critic_params, batch["obs"], batch["action"])
    loss = jnp.sum(jnp.mean(jnp.square(q - jax.lax.stop_gradient(target)), axis=-1))
    return loss, q.mean()


def actor_loss(cfg, action_size, actor_params, state: SACState, obs: jax.Array, key) -> tuple:
    actor, critic = networks(cfg, action_size)
    action, log_prob = sample_action(actor, actor_params, obs, key)
    q = critic.apply(state.critic_params, obs, action)
    alpha = jnp.exp(state.log_alpha)
    return jnp.mean(alpha * log_prob - jnp.min(q, axis=0)), log_prob


def alpha_loss(log_alpha: jax.Array, log_prob: jax.Array, target: float) -> jax.Array:
    """L(alpha) = E[-alpha (log pi + H_target)]; lowers alpha when entropy is above target."""
    return jnp.mean(-jnp.exp(log_alpha) * jax.lax.stop_gradient(log_prob + target))


def gradient_update(cfg: SACConfig, action_size: int, state: SACState, _=None):
    """One SAC update on a fresh minibatch: critics, actor, temperature, targets."""
    tx = optimizer(cfg)
    key, sample_key, critic_key, actor_key = jax.random.split(state.key, 4)
    batch = sample(state.buffer, sample_key, cfg.batch_size)

    (c_loss, q_mean), c_grads = jax.value_and_grad(
        partial(critic_loss, cfg, action_size), has_aux=True
    )(state.critic_params, state, batch, critic_key)
    c_updates, critic_opt = tx.update(c_grads, state.critic_opt, state.critic_params)
    critic_params = optax.apply_updates(state.critic_params, c_updates)
    state = state.replace(critic_params=critic_params, critic_opt=critic_opt)

    (a_loss, log_prob), a_grads = jax.value_and_grad(
        partial(actor_loss, cfg, action_size), has_aux=True
    )(state.actor_params, state, batch["obs"], actor_key)
    a_updates, actor_opt = tx.update(a_grads, state.actor_opt, state.actor_params)
    actor_params = optax.apply_updates(state.actor_params, a_updates)

    log_alpha, alpha_opt = state.log_alpha, state.alpha_opt
    t_loss = alpha_loss(log_alpha, log_prob, target_entropy(cfg, action_size))
    if cfg.autotune_alpha:
        t_grad = jax.grad(alpha_loss)(log_alpha, log_prob, target_entropy(cfg, action_size))
        t_updates, alpha_opt = temperature_optimizer(cfg).update(t_grad, alpha_opt, log_alpha)
        log_alpha = optax.apply_updates(log_alpha, t_updates)

    state = state.replace(
        actor_params=actor_params,
        actor_opt=actor_opt,
        log_alpha=log_alpha,
        alpha_opt=alpha_opt,
        target_critic_params=ops.soft_update(state.target_critic_params, critic_params, cfg.tau),
        key=key,
    )
    metrics = {
        "critic_loss": c_loss,
        "actor_loss": a_loss,
        "alpha_loss": t_loss,
        "alpha": jnp.exp(log_alpha),
        "entropy": -log_prob.mean(),
        "q_mean": q_mean,
    }
    return state, metrics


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
        return sample_action(actor, state.actor_params, ts.obs, act_key)[0]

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


# what gradient_update changes; the rest of the state (buffer, environments, counters) it only reads
LEARNER_FIELDS = (
    "actor_params",
    "critic_params",
    "target_critic_params",
    "log_alpha",
    "actor_opt",
    "critic_opt",
    "alpha_opt",
    "key",
)


def keep_learner_if(learning: jax.Array, new: SACState, old: SACState) -> SACState:
    """``old`` with the learner's fields of ``new`` where ``learning`` ([] bool), its own elsewhere.
    Only those fields are selected: the replay buffer never passes through the select."""
    return old.replace(
        **{
            f: jax.tree.map(
                lambda n, o: jnp.where(learning, n, o), getattr(new, f), getattr(old, f)
            )
            for f in LEARNER_FIELDS
        }
    )


def _iteration(cfg: SACConfig, env: TrainEnv, learning: jax.Array, state: SACState):
    """One logged iteration, warm-up or learning as ``learning`` ([] bool) says. One program
    serves both: the warm-up's updates are computed and discarded (``keep_learner_if``), which
    costs warmup_steps x updates_per_step / num_envs updates per seed (0.5% to 0.7% of the study
    presets' 1M) and saves the second copy of the MJX step a ``lax.cond`` between two iteration
    bodies compiled. A per-step ``lax.cond`` around the updates instead made XLA copy the 1M-row
    buffer every step on the CPU (NOTES entry 9)."""

    def vec_step(state, _):
        state, ended = env_step(cfg, env, state, random_actions=~learning)
        new, m = jax.lax.scan(
            partial(gradient_update, cfg, env.action_size),
            state,
            None,
            length=cfg.updates_per_step,
        )
        state = keep_learner_if(learning, new, state)
        # the warm-up logs no losses, and the temperature it starts from
        m = {
            k: jnp.where(
                learning, jnp.mean(v), jnp.exp(state.log_alpha) if k == "alpha" else jnp.nan
            )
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
    finite = jnp.all(
        jnp.array(
            [
                jnp.all(jnp.isfinite(x))
                for x in jax.tree.leaves((state.actor_params, state.critic_params))
            ]
        )
    ) & jnp.isfinite(state.log_alpha)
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
    return {"actor": state.actor_params}


def act_policy(cfg: SACConfig, action_size: int, policy: dict, obs: jax.Array):
    """tanh of the policy mean: obs [N, D] -> [N, A]."""
    actor, _ = networks(cfg, action_size)
    mean, _ = actor.apply(policy["actor"], obs)
    return jnp.tanh(mean)


def act_deterministic(cfg: SACConfig, action_size: int, state: SACState, obs: jax.Array):
    """tanh of the policy mean: obs [N, D] -> [N, A]."""
    return act_policy(cfg, action_size, policy_of(state), obs)


def make_chunk(cfg: SACConfig, env: TrainEnv, num: int):
    """(state, start_iteration) -> (state, metrics [num]): ``num`` iterations from ``start``."""
    return training.make_chunk(update, act_deterministic, cfg, env, num)


def make_train(cfg: SACConfig, env: TrainEnv):
    """train(key) -> (final state, metrics with leaves [num_iterations])."""
    return training.make_train(init, update, act_deterministic, cfg, env)


def memory_bytes(cfg: SACConfig, env: TrainEnv, seeds: int) -> int:
    """Estimated device bytes: replay buffers plus networks, targets and Adam moments, all seeds."""
    obs, act = env.observation_size, env.action_size
    row = {
        "obs": jnp.zeros((cfg.num_envs, obs)),
        "action": jnp.zeros((cfg.num_envs, act)),
        "reward": jnp.zeros((cfg.num_envs,)),
        "next_obs": jnp.zeros((cfg.num_envs, obs)),
        "terminated": jnp.zeros((cfg.num_envs,)),
    }

    def mlp_params(sizes):
        return sum((a + 1) * b for a, b in zip(sizes[:-1], sizes[1:], strict=True))

    actor = mlp_params([obs, *cfg.actor_hidden, 2 * act])
    critic = 2 * mlp_params([obs + act, *cfg.critic_hidden, 1])
    params = 3 * actor + 4 * critic  # actor + 2 Adam moments; critic, target, 2 moments
    return seeds * (bytes_per_seed(cfg.capacity_rows, row) + 4 * params)
