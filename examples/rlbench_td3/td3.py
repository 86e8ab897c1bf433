"""TD3: a deterministic tanh actor, twin critics trained toward the smaller target Q of a
smoothed target action, the actor and the targets updated every ``policy_delay`` critic
updates. Built from rlbench's public pieces (its replay buffer, networks, Polyak update and the
episode statistics); it follows the algorithm protocol of ``rlbench.training``: ``init``,
``update`` (one logged iteration), ``policy_of``, ``act_policy``, ``memory_bytes`` and
``first_learning_iteration``. Everything is one seed; rlbench adds the seed axis.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import jax
import jax.numpy as jnp
import optax
from flax import struct

from rlbench import training
from rlbench.config import OffPolicySchedule, option
from rlbench.config.checks import require
from rlbench.core.buffer import ReplayBuffer, init_buffer, insert, sample
from rlbench.core.networks import MLP, TwinQ
from rlbench.core.ops import soft_update
from rlbench.envs import TimeStep, TrainEnv


@dataclass(frozen=True)
class TD3Config(OffPolicySchedule):
    """TD3 with target policy smoothing and delayed actor updates."""

    PREFIX = "algo."
    # what sweep.algo.FIELD=[...] may batch beside the seeds: no array shape or branch uses them
    SWEEPABLE = ("learning_rate", "gamma", "tau", "exploration_noise", "policy_noise", "noise_clip")
    total_steps: int = option(1_000_000, "environment steps per seed")
    num_envs: int = option(1, "parallel environments per seed")
    learning_rate: float = option(3e-4, "Adam step size of actor and critics")
    gamma: float = option(0.99, "discount")
    tau: float = option(0.005, "Polyak factor of the targets")
    batch_size: int = option(256, "transitions per gradient update")
    buffer_size: int = option(1_000_000, "replay buffer transitions per seed")
    warmup_steps: int = option(5_000, "uniform random actions first")
    updates_per_step: int = option(1, "critic updates per vectorised step")
    policy_delay: int = option(2, "critic updates per actor and target update")
    exploration_noise: float = option(
        0.1, "std of the Gaussian noise added to actions when collecting"
    )
    policy_noise: float = option(0.2, "std of the target policy smoothing noise")
    noise_clip: float = option(0.5, "the smoothing noise is clipped to +-noise_clip")
    actor_hidden: tuple = option((256, 256), "actor hidden widths")
    critic_hidden: tuple = option((256, 256), "critic hidden widths")
    log_every: int = option(1000, "environment steps per seed between metrics rows")
    eval_every: int = option(10, "iterations between deterministic evaluations")
    eval_episodes: int = option(5, "episodes per evaluation")

    def __post_init__(self):
        for name in ("total_steps", "num_envs", "batch_size", "buffer_size", "log_every"):
            value = getattr(self, name)
            require(
                isinstance(value, int) and value > 0, f"algo.{name}", "a positive integer", value
            )
        for name in ("updates_per_step", "policy_delay", "eval_every", "eval_episodes"):
            value = getattr(self, name)
            require(
                isinstance(value, int) and value > 0, f"algo.{name}", "a positive integer", value
            )
        require(0 < self.gamma <= 1, "algo.gamma", "in (0, 1]", self.gamma)
        require(0 < self.tau <= 1, "algo.tau", "in (0, 1]", self.tau)
        require(self.learning_rate > 0, "algo.learning_rate", "> 0", self.learning_rate)
        require(
            self.log_every % self.num_envs == 0,
            "algo.log_every",
            "a multiple of algo.num_envs",
            self.log_every,
        )
        require(
            self.total_steps % self.log_every == 0,
            "algo.total_steps",
            "a multiple of algo.log_every",
            self.total_steps,
        )
        require(
            self.warmup_steps % self.log_every == 0,
            "algo.warmup_steps",
            "a multiple of algo.log_every",
            self.warmup_steps,
        )
        require(
            self.warmup_steps < self.total_steps,
            "algo.warmup_steps",
            "below algo.total_steps",
            self.warmup_steps,
        )
        require(
            self.buffer_size >= self.batch_size,
            "algo.buffer_size",
            ">= algo.batch_size",
            self.buffer_size,
        )


@struct.dataclass
class TD3State:
    """One seed's TD3: networks, targets, optimiser states, buffer, environments, counters."""

    actor_params: dict
    critic_params: dict
    target_actor_params: dict
    target_critic_params: dict
    actor_opt: optax.OptState
    critic_opt: optax.OptState
    buffer: ReplayBuffer
    env_state: TimeStep  # leaves [num_envs, ...]
    key: jax.Array
    updates: jax.Array  # [] int32, critic updates made
    env_steps: jax.Array  # [] int32
    episodes: jax.Array  # [] int32
    diverged: jax.Array  # [] bool


@dataclass(frozen=True)
class TD3Spec:
    """What a TD3 program holds fixed, built once from its config (``spec``) and passed to the
    functions below: the config, the action size, the networks and the optimiser."""

    cfg: TD3Config
    action_size: int
    actor: MLP
    critic: TwinQ
    tx: optax.GradientTransformation


def spec(cfg: TD3Config, action_size: int) -> TD3Spec:
    actor, critic = MLP(cfg.actor_hidden, action_size), TwinQ(cfg.critic_hidden)
    return TD3Spec(cfg, action_size, actor, critic, optax.adam(cfg.learning_rate))


def actor_action(actor, params, obs: jax.Array) -> jax.Array:
    """obs [..., D] -> tanh(actor(obs)) [..., A], in (-1, 1)."""
    return jnp.tanh(actor.apply(params, obs))


def init(cfg: TD3Config, env: TrainEnv, key: jax.Array) -> TD3State:
    key, actor_key, critic_key, env_key = jax.random.split(key, 4)
    sp = spec(cfg, env.action_size)
    obs, act = jnp.zeros((env.observation_size,)), jnp.zeros((env.action_size,))
    actor_params = sp.actor.init(actor_key, obs)
    critic_params = sp.critic.init(critic_key, obs, act)
    env_state = jax.vmap(env.reset)(jax.random.split(env_key, cfg.num_envs))
    example = _row(env_state, env_state, jnp.zeros((cfg.num_envs, env.action_size)))
    zero = jnp.zeros((), jnp.int32)
    return TD3State(
        actor_params=actor_params,
        critic_params=critic_params,
        target_actor_params=actor_params,
        target_critic_params=critic_params,
        actor_opt=sp.tx.init(actor_params),
        critic_opt=sp.tx.init(critic_params),
        buffer=init_buffer(cfg.capacity_rows, example),
        env_state=env_state,
        key=key,
        updates=zero,
        env_steps=zero,
        episodes=zero,
        diverged=jnp.zeros((), bool),
    )


def _row(ts: TimeStep, nxt: TimeStep, action: jax.Array) -> dict:
    return {
        "obs": ts.obs,
        "action": action,
        "reward": nxt.reward,
        "next_obs": nxt.final_obs,
        "terminated": nxt.terminated,
    }


def critic_loss(sp: TD3Spec, critic_params, state: TD3State, batch: dict, key) -> jax.Array:
    """Both critics' squared error to r + gamma (1 - terminated) min Q'(s', a'), a' the target
    actor's action plus clipped Gaussian noise; batch leaves [B, ...]."""
    cfg, actor, critic = sp.cfg, sp.actor, sp.critic
    noise = jnp.clip(
        cfg.policy_noise * jax.random.normal(key, batch["action"].shape),
        -cfg.noise_clip,
        cfg.noise_clip,
    )
    next_action = jnp.clip(
        actor_action(actor, state.target_actor_params, batch["next_obs"]) + noise, -1.0, 1.0
    )
    next_q = critic.apply(state.target_critic_params, batch["next_obs"], next_action).min(axis=0)
    target = batch["reward"] + cfg.gamma * (1.0 - batch["terminated"]) * next_q
    q = critic.apply(critic_params, batch["obs"], batch["action"])
    return jnp.sum(jnp.mean(jnp.square(q - jax.lax.stop_gradient(target)), axis=-1))


def actor_loss(sp: TD3Spec, actor_params, state: TD3State, obs: jax.Array) -> jax.Array:
    """-Q1(s, actor(s)): the first critic's value of the actor's own action; obs [B, D]."""
    action = actor_action(sp.actor, actor_params, obs)
    return -sp.critic.apply(state.critic_params, obs, action)[0].mean()


LEARNER = (
    "actor_params",
    "critic_params",
    "target_actor_params",
    "target_critic_params",
    "actor_opt",
    "critic_opt",
    "key",
    "updates",
)  # what the updates change (the buffer stays outside their loop: no copy of it per step)


def gradient_update(sp: TD3Spec, buffer: ReplayBuffer, state: TD3State, _):
    """One critic update; every policy_delay-th also updates the actor and the targets.
    ``state`` carries no buffer here (it is ``buffer``)."""
    cfg, tx = sp.cfg, sp.tx
    key, sample_key, noise_key = jax.random.split(state.key, 3)
    batch = sample(buffer, sample_key, cfg.batch_size)
    c_loss, grads = jax.value_and_grad(partial(critic_loss, sp))(
        state.critic_params, state, batch, noise_key
    )
    updates, critic_opt = tx.update(grads, state.critic_opt, state.critic_params)
    state = state.replace(
        critic_params=optax.apply_updates(state.critic_params, updates), critic_opt=critic_opt
    )
    a_loss, grads = jax.value_and_grad(partial(actor_loss, sp))(
        state.actor_params, state, batch["obs"]
    )
    updates, actor_opt = tx.update(grads, state.actor_opt, state.actor_params)
    delayed = state.replace(
        actor_params=optax.apply_updates(state.actor_params, updates),
        actor_opt=actor_opt,
        target_actor_params=soft_update(state.target_actor_params, state.actor_params, cfg.tau),
        target_critic_params=soft_update(state.target_critic_params, state.critic_params, cfg.tau),
    )
    now = (state.updates + 1) % cfg.policy_delay == 0
    state = jax.tree.map(lambda d, s: jnp.where(now, d, s), delayed, state)
    state = state.replace(key=key, updates=state.updates + 1)
    return state, {"critic_loss": c_loss, "actor_loss": a_loss}


def env_step(sp: TD3Spec, env: TrainEnv, state: TD3State, random_actions: jax.Array):
    """Step every environment once (uniform actions in the warm-up, else the actor's plus
    Gaussian exploration noise) and store the transitions."""
    cfg, actor = sp.cfg, sp.actor
    key, act_key = jax.random.split(state.key)
    ts = state.env_state
    uniform = jax.random.uniform(act_key, (cfg.num_envs, env.action_size), minval=-1, maxval=1)
    noisy = actor_action(actor, state.actor_params, ts.obs)
    noisy = jnp.clip(noisy + cfg.exploration_noise * jax.random.normal(act_key, noisy.shape), -1, 1)
    action = jnp.where(random_actions, uniform, noisy)
    nxt = jax.vmap(env.step)(ts, action)
    buffer = insert(state.buffer, _row(ts, nxt, action))
    state = state.replace(
        buffer=buffer, env_state=nxt, key=key, env_steps=state.env_steps + cfg.num_envs
    )
    return state, (nxt.done, nxt.done_return, nxt.done_length)


def update(cfg: TD3Config, env: TrainEnv, state: TD3State, iteration) -> tuple[TD3State, dict]:
    """One logged iteration: log_every / num_envs vectorised steps, each followed by
    updates_per_step updates once the warm-up (iterations below warmup_iterations) is over."""
    learning = jnp.asarray(iteration) >= cfg.warmup_iterations
    sp = spec(cfg, env.action_size)

    def vec_step(state, _):
        state, ended = env_step(sp, env, state, ~learning)
        step = partial(gradient_update, sp, state.buffer)
        new, m = jax.lax.scan(step, state.replace(buffer=None), None, cfg.updates_per_step)
        kept = {
            f: jax.tree.map(
                lambda n, o: jnp.where(learning, n, o), getattr(new, f), getattr(state, f)
            )
            for f in LEARNER
        }
        m = {k: jnp.where(learning, v.mean(), jnp.nan) for k, v in m.items()}
        return state.replace(**kept), (ended, m)

    state, ((done, ret, length), m) = jax.lax.scan(
        vec_step, state, None, length=cfg.env_steps_per_iter_per_env
    )
    finite = training.all_finite((state.actor_params, state.critic_params))
    return training.close_iteration(state, done, ret, length, finite, jax.tree.map(jnp.mean, m))


def policy_of(state: TD3State) -> dict:
    return {"actor": state.actor_params}


def act_policy(cfg: TD3Config, action_size: int, policy: dict, obs: jax.Array) -> jax.Array:
    """The actor's action: obs [N, D] -> [N, A]."""
    return actor_action(spec(cfg, action_size).actor, policy["actor"], obs)


def memory_bytes(cfg: TD3Config, env: TrainEnv) -> int:
    state = jax.eval_shape(partial(init, cfg, env), jax.random.PRNGKey(0))
    widths = max((*cfg.actor_hidden, *cfg.critic_hidden))
    return training.tree_bytes(state) + 8 * cfg.batch_size * widths * 4


def first_learning_iteration(cfg: TD3Config) -> int:
    return cfg.warmup_iterations
