"""SAC with twin critics, Polyak-averaged target critics and automatic temperature.

The learner itself (losses and gradient steps) is ``rlbench.algos.sac.learner``. One logged
iteration is ``log_every`` environment steps per seed: each vectorised step of the
``num_envs`` environments is followed by ``updates_per_step`` gradient updates. The first
``warmup_steps`` use uniform random actions and make no updates. Everything, the replay buffer
included, lives inside the jitted scan; seeds are added from outside with ``jax.vmap``.
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
from flax import struct

from rlbench import training
from rlbench.algos.sac.config import SACConfig
from rlbench.algos.sac.learner import Noise, SACLearner, SACSpec, learn, sample_action, spec
from rlbench.core.buffer import ReplayBuffer, init_buffer, insert, sample, sample_n_step
from rlbench.core.normalize import RunningStats, apply_stats, init_stats, update_stats
from rlbench.core.ops import dot_algorithm
from rlbench.envs import TimeStep, TrainEnv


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
    # running statistics of the observations acted on (normalize_obs), else None; the buffer
    # keeps raw observations, standardised by the current statistics when a batch is drawn
    obs_stats: RunningStats | None = None


def transition_row(
    ts: TimeStep, nxt: TimeStep, action: jax.Array, reward: jax.Array, n_step: int = 1
) -> dict:
    """One vectorised step as the buffer stores it: leaves [num_envs, ...]. n-step returns also
    keep where an episode ended (terminated or truncated), where a sequence must stop."""
    row = {
        "obs": ts.obs,
        "action": action,
        "reward": reward,
        "next_obs": nxt.final_obs,
        "terminated": nxt.terminated,
    }
    if n_step > 1:
        row["ended"] = jnp.maximum(nxt.terminated, nxt.truncated)
    return row


def standardized(batch: dict, stats: RunningStats | None) -> dict:
    """The batch with ``obs`` and ``next_obs`` standardised by ``stats`` (unchanged for None)."""
    if stats is None:
        return batch
    return {
        **batch,
        "obs": apply_stats(stats, batch["obs"]),
        "next_obs": apply_stats(stats, batch["next_obs"]),
    }


def draw(
    cfg: SACConfig,
    buffer: ReplayBuffer,
    key: jax.Array,
    batch_size: int,
    stats: RunningStats | None = None,
) -> dict:
    """A minibatch of ``batch_size`` transitions (n-step ones if cfg.n_step > 1), its
    observations standardised by ``stats`` where given; leaves [B, ...]."""
    if cfg.n_step > 1:
        batch = sample_n_step(buffer, key, batch_size, cfg.n_step, cfg.gamma)
    else:
        batch = sample(buffer, key, batch_size)
    return standardized(batch, stats)


def shaped_reward(cfg: SACConfig, nxt: TimeStep) -> jax.Array:
    """The learner's reward: the environment's, optionally with the study's height shaping
    (+1 where the observation's torso z, obs[0], is >= 0, else -2), times reward_scale."""
    reward = nxt.reward
    if cfg.modified_reward:
        reward = reward + jnp.where(nxt.final_obs[..., 0] < 0.0, -2.0, 1.0)
    return reward * cfg.reward_scale


def init(cfg: SACConfig, env: TrainEnv, key: jax.Array) -> SACState:
    key, actor_key, critic_key, env_key = jax.random.split(key, 4)
    sp = spec(cfg, env.action_size)
    obs = jnp.zeros((env.observation_size,))
    act = jnp.zeros((env.action_size,))
    actor_params = sp.actor.init(actor_key, obs)
    critic_params = sp.critic.init(critic_key, obs, act)
    env_state = jax.vmap(env.reset)(jax.random.split(env_key, cfg.num_envs))
    example = transition_row(
        env_state,
        env_state,
        jnp.zeros((cfg.num_envs, env.action_size)),
        env_state.reward,
        cfg.n_step,
    )
    log_alpha = jnp.log(jnp.float32(cfg.init_alpha))
    learner = SACLearner(
        actor_params=actor_params,
        critic_params=critic_params,
        target_critic_params=critic_params,
        log_alpha=log_alpha,
        actor_opt=sp.tx.init(actor_params),
        critic_opt=sp.tx.init(critic_params),
        alpha_opt=sp.alpha_tx.init(log_alpha),
    )
    return SACState(
        learner=learner,
        buffer=init_buffer(cfg.capacity_rows, example),
        env_state=env_state,
        key=key,
        env_steps=jnp.zeros((), jnp.int32),
        episodes=jnp.zeros((), jnp.int32),
        diverged=jnp.zeros((), bool),
        obs_stats=init_stats(env.observation_size) if cfg.normalize_obs else None,
    )


def gradient_update(sp: SACSpec, buffer: ReplayBuffer, carry, _=None, stats=None):
    """One SAC update on a fresh minibatch of ``buffer`` (observations standardised by
    ``stats`` where given), its randomness split off the key.
    carry = (learner, key) -> ((learner, key), metrics of scalars)."""
    learner, key = carry
    key, sample_key, critic_key, actor_key = jax.random.split(key, 4)
    batch = draw(sp.cfg, buffer, sample_key, sp.cfg.batch_size, stats)
    learner, metrics = learn(sp, learner, batch, critic_key, actor_key)
    return (learner, key), metrics


def draw_block(
    cfg: SACConfig,
    action_size: int,
    buffer: ReplayBuffer,
    key: jax.Array,
    stats: RunningStats | None = None,
):
    """Every minibatch and all the policy noise one vectorised step's updates_per_step updates
    use, drawn at once (one gather from the buffer instead of one per update): (batch with
    leaves [U, B, ...], noise [U, 2, B, A]); the same distribution as per-update draws."""
    sample_key, noise_key = jax.random.split(key)
    u, b = cfg.updates_per_step, cfg.batch_size
    flat = draw(cfg, buffer, sample_key, u * b, stats)
    batch = jax.tree.map(lambda x: x.reshape((u, b) + x.shape[1:]), flat)
    return batch, jax.random.normal(noise_key, (u, 2, b, action_size))


def block_update(sp: SACSpec, learner: SACLearner, xs):
    """One SAC update on a minibatch and noise drawn ahead (``draw_block``): xs = (batch with
    leaves [B, ...], noise [2, B, A]) -> (learner, metrics of scalars)."""
    batch, noise = xs
    return learn(sp, learner, batch, Noise(noise[0]), Noise(noise[1]))


def updates(sp: SACSpec, state: SACState):
    """A vectorised step's updates_per_step updates, their dots computed with
    ``algo.update_precision``. -> ((learner, key), metrics [U])."""
    with dot_algorithm(sp.cfg.update_precision):
        return _updates(sp, state)


def _updates(sp: SACSpec, state: SACState):
    cfg = sp.cfg
    if cfg.block_sampling:
        key, block_key = jax.random.split(state.key)
        xs = draw_block(cfg, sp.action_size, state.buffer, block_key, state.obs_stats)
        step = partial(block_update, sp)
        learner, m = jax.lax.scan(step, state.learner, xs, unroll=cfg.update_unroll)
        return (learner, key), m
    return jax.lax.scan(
        partial(gradient_update, sp, state.buffer, stats=state.obs_stats),
        (state.learner, state.key),
        None,
        length=cfg.updates_per_step,
        unroll=cfg.update_unroll,
    )


def env_step(sp: SACSpec, env: TrainEnv, state: SACState, random_actions):
    """Step every environment once and store the transitions; returns (state, ended-episode info).

    random_actions: a Python bool, or a traced [] bool (the warm-up decided inside the program;
    both actions are drawn from the same key, so either choice matches the static one)."""
    cfg = sp.cfg
    key, act_key = jax.random.split(state.key)
    ts = state.env_state
    stats = state.obs_stats
    if stats is not None:  # the statistics include the observations about to be acted on
        stats = update_stats(stats, ts.obs)

    def uniform():
        return jax.random.uniform(act_key, (cfg.num_envs, env.action_size), minval=-1, maxval=1)

    def policy():
        obs = apply_stats(stats, ts.obs)
        return sample_action(sp.actor, state.learner.actor_params, obs, act_key)[0]

    if isinstance(random_actions, bool):
        action = uniform() if random_actions else policy()
    else:
        action = jnp.where(random_actions, uniform(), policy())
    nxt = jax.vmap(env.step)(ts, action)
    row = transition_row(ts, nxt, action, shaped_reward(cfg, nxt), cfg.n_step)
    buffer = insert(state.buffer, row)
    state = state.replace(
        buffer=buffer,
        env_state=nxt,
        key=key,
        env_steps=state.env_steps + cfg.num_envs,
        obs_stats=stats,
    )
    return state, (nxt.done, nxt.done_return, nxt.done_length)


def keep_if(learning: jax.Array, new, old):
    """``new`` where ``learning`` ([] bool), else ``old``, leaf by leaf (same trees)."""
    return jax.tree.map(lambda n, o: jnp.where(learning, n, o), new, old)


def _iteration(sp: SACSpec, env: TrainEnv, learning: jax.Array, state: SACState):
    """One logged iteration, warm-up or learning as ``learning`` ([] bool) says. One program
    serves both: the warm-up's updates are computed and discarded (``keep_if`` on the learner
    and its key; the replay buffer never passes through the select), which costs
    warmup_steps x updates_per_step / num_envs updates per seed (0.5% to 0.7% of the study
    presets' 1M) and saves the second copy of the MJX step a ``lax.cond`` between two iteration
    bodies compiled. A per-step ``lax.cond`` around the updates instead made XLA copy the 1M-row
    buffer every step on the CPU (docs/performance.md)."""

    def vec_step(state, _):
        state, ended = env_step(sp, env, state, random_actions=~learning)
        new, m = updates(sp, state)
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
        vec_step, state, None, length=sp.cfg.env_steps_per_iter_per_env
    )
    return state, done, ret, length, jax.tree.map(jnp.mean, m)


def update(cfg: SACConfig, env: TrainEnv, state: SACState, iteration) -> tuple[SACState, dict]:
    """One logged iteration (log_every environment steps per seed); ``iteration`` (the scan's
    index) below ``warmup_iterations`` is warm-up."""
    # an array even for a Python int (then ~ is a logical not, never -1 or -2)
    learning = jnp.asarray(iteration) >= cfg.warmup_iterations
    state, done, ret, length, learn_m = _iteration(spec(cfg, env.action_size), env, learning, state)
    learner = state.learner
    finite = training.all_finite((learner.actor_params, learner.critic_params, learner.log_alpha))
    learn_m = {**learn_m, "buffer_size": state.buffer.size * cfg.num_envs}
    return training.close_iteration(state, done, ret, length, finite, learn_m)


def policy_of(state: SACState) -> dict:
    """What acting needs and nothing more (the run's small ``policy.msgpack``; no buffer): the
    actor, and the observation statistics where the run normalises observations."""
    policy = {"actor": state.learner.actor_params}
    if state.obs_stats is not None:
        policy["obs_stats"] = state.obs_stats
    return policy


def act_policy(cfg: SACConfig, action_size: int, policy: dict, obs: jax.Array):
    """tanh of the policy mean: obs [N, D] -> [N, A]."""
    obs = apply_stats(policy.get("obs_stats") if cfg.normalize_obs else None, obs)
    mean, _ = spec(cfg, action_size).actor.apply(policy["actor"], obs)
    return jnp.tanh(mean)


def memory_bytes(cfg: SACConfig, env: TrainEnv) -> int:
    """Device bytes one seed needs: its whole state (replay buffer, networks, targets, Adam
    moments, environments) from ``jax.eval_shape`` of ``init``, plus a minibatch's activations."""
    state = jax.eval_shape(partial(init, cfg, env), jax.random.PRNGKey(0))
    widths = max((*cfg.actor_hidden, *cfg.critic_hidden))
    return training.tree_bytes(state) + 8 * cfg.batch_size * widths * 4


def first_learning_iteration(cfg: SACConfig) -> int:
    """The first logged iteration that learns: the one after the warm-up's random actions."""
    return cfg.warmup_iterations
