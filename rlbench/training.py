"""Pieces both algorithms share: the iteration scan with periodic evaluation, and evaluation.

An algorithm supplies ``update(cfg, env, state, iteration) -> (state, metrics)`` (one logged
iteration) and ``act_deterministic(cfg, action_size, state, obs [N, D]) -> actions [N, A]``; its
state record carries the seed's ``key``. Everything here is unbatched over seeds.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial

import jax
import jax.numpy as jnp

from rlbench.envs import TrainEnv


def episode_stats(done: jax.Array, done_return: jax.Array, done_length: jax.Array) -> dict:
    """Statistics of the episodes that ended in a rollout; inputs [T, B]. NaN where none ended."""
    n = done.sum()
    has = n > 0
    nan = jnp.float32(jnp.nan)
    big = jnp.float32(jnp.inf)
    mean_ret = jnp.where(has, (done_return * done).sum() / jnp.maximum(n, 1), nan)
    mean_len = jnp.where(has, (done_length * done).sum() / jnp.maximum(n, 1), nan)
    min_ret = jnp.where(has, jnp.where(done > 0, done_return, big).min(), nan)
    max_ret = jnp.where(has, jnp.where(done > 0, done_return, -big).max(), nan)
    return {
        "episodes_in_iter": n.astype(jnp.float32),
        "return_mean": mean_ret,
        "return_min": min_ret,
        "return_max": max_ret,
        "length_mean": mean_len,
    }


def evaluate(
    env: TrainEnv,
    act: Callable[[jax.Array], jax.Array],
    key: jax.Array,
    num_episodes: int,
) -> jax.Array:
    """Mean undiscounted return of ``num_episodes`` fresh episodes under a deterministic policy.

    act: obs [N, D] -> actions [N, A] (already within the action bounds). Runs the full time limit
    and counts each episode's rewards up to its first end.
    """
    ts = jax.vmap(env.reset)(jax.random.split(key, num_episodes))

    def body(carry, _):
        ts, alive, total = carry
        ts = jax.vmap(env.step)(ts, act(ts.obs))
        total = total + alive * ts.reward
        alive = alive * (1.0 - ts.done)
        return (ts, alive, total), None

    init = (ts, jnp.ones(num_episodes), jnp.zeros(num_episodes))
    (_, _, total), _ = jax.lax.scan(body, init, None, length=env.episode_length)
    return total.mean()


def scan_iterations(
    update: Callable,
    evaluate_at: Callable,
    state,
    start: jax.Array | int,
    num: int,
    eval_every: int,
    total: int,
):
    """Run ``num`` iterations from iteration index ``start``: ``update(state, i) -> (state,
    metrics)`` and ``evaluate_at(state, i) -> mean return``. Every ``eval_every``-th one (counting
    from 1) also evaluates, and so does the run's last (index ``total - 1``), so that a run's final
    evaluation is always of its final policy. Returns (state, metrics with leaves [num]). The
    iteration index is the scan's own input, not part of the seed-batched state, so under ``vmap``
    the evaluation stays a real branch rather than being computed every iteration."""

    def body(state, i):
        state, metrics = update(state, i)
        metrics["eval_return"] = jax.lax.cond(
            ((i + 1) % eval_every == 0) | (i + 1 == total),
            lambda s: evaluate_at(s, i).astype(jnp.float32),
            lambda s: jnp.float32(jnp.nan),
            state,
        )
        return state, metrics

    return jax.lax.scan(body, state, start + jnp.arange(num))


def evaluate_state(act_deterministic: Callable, cfg, env: TrainEnv, state, iteration) -> jax.Array:
    """The periodic evaluation of ``state`` at ``iteration``: fresh episodes from a key of its own."""
    key = jax.random.fold_in(jax.random.fold_in(state.key, 0xE5A1), iteration)
    act = partial(act_deterministic, cfg, env.action_size, state)
    return evaluate(env, act, key, cfg.eval_episodes)


def make_chunk(update: Callable, act_deterministic: Callable, cfg, env: TrainEnv, num: int):
    """(state, start_iteration) -> (state, metrics [num]): ``num`` iterations from ``start``."""
    return lambda state, start: scan_iterations(
        partial(update, cfg, env),
        partial(evaluate_state, act_deterministic, cfg, env),
        state,
        start,
        num,
        cfg.eval_every,
        cfg.num_iterations,
    )


def make_train(init: Callable, update: Callable, act_deterministic: Callable, cfg, env: TrainEnv):
    """train(key) -> (final state, metrics with leaves [num_iterations]); ``init(cfg, env, key)``."""
    chunk = make_chunk(update, act_deterministic, cfg, env, cfg.num_iterations)
    return lambda key: chunk(init(cfg, env, key), 0)
