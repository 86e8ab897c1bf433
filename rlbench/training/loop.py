"""What every algorithm shares: the iteration scan with periodic evaluation, the deterministic
episode rollout (training's evaluations and ``rlbench.evaluate`` both use it), and the wrappers
that turn an algorithm module into ``chunk(state, start)`` and ``train(key)``.

An algorithm module supplies ``init(cfg, env, key) -> state``, ``update(cfg, env, state,
iteration) -> (state, metrics)`` (one logged iteration), ``policy_of(state) -> policy`` and
``act_policy(cfg, action_size, policy, obs [N, D]) -> actions [N, A]``; its state carries the
seed's ``key``. Everything here is unbatched over seeds.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial

import jax
import jax.numpy as jnp

from rlbench.envs import TrainEnv


def all_finite(tree) -> jax.Array:
    """[] bool: every element of every leaf is finite."""
    return jnp.all(jnp.array([jnp.all(jnp.isfinite(x)) for x in jax.tree.leaves(tree)]))


def tree_bytes(tree) -> int:
    """Bytes of every array (or ``jax.ShapeDtypeStruct``) in a pytree."""
    return sum(x.size * jnp.dtype(x.dtype).itemsize for x in jax.tree.leaves(tree))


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


def close_iteration(state, done, done_return, done_length, finite, learn_metrics: dict):
    """The end of an off-policy logged iteration: count the episodes that ended (inputs [T, B],
    as ``episode_stats``), mark the seed diverged where ``finite`` ([] bool) is false, and gather
    the iteration's metrics (the learner's ``learn_metrics`` among them). ``state`` has
    ``env_steps``, ``episodes`` and ``diverged``. -> (state, metrics of scalars)."""
    ep = episode_stats(done, done_return, done_length)
    state = state.replace(
        episodes=state.episodes + ep["episodes_in_iter"].astype(jnp.int32),
        diverged=state.diverged | ~finite,
    )
    metrics = {
        "env_steps": state.env_steps,
        "episodes": state.episodes,
        **ep,
        **learn_metrics,
        "diverged": state.diverged,
    }
    return state, metrics


def run_episodes(
    env: TrainEnv,
    act: Callable[[jax.Array], jax.Array],
    key: jax.Array,
    num_episodes: int,
    steps: int | None = None,
    record: Callable | None = None,
):
    """``num_episodes`` fresh episodes under a deterministic policy, stepped together.

    act: obs [N, D] -> actions [N, A] (already within the action bounds). Runs ``steps`` steps
    (the time limit by default) and counts each episode's rewards up to its first end.
    record(ts, next_ts, alive [N]) -> a pytree of one step's records, if given.
    Returns (returns [N], records with leaves [T, N, ...] or None).
    """
    ts = jax.vmap(env.reset)(jax.random.split(key, num_episodes))

    def body(carry, _):
        ts, alive, total = carry
        nxt = jax.vmap(env.step)(ts, act(ts.obs))
        total = total + alive * nxt.reward
        rec = None if record is None else record(ts, nxt, alive)
        alive = alive * (1.0 - nxt.done)
        return (nxt, alive, total), rec

    init = (ts, jnp.ones(num_episodes), jnp.zeros(num_episodes))
    (_, _, total), records = jax.lax.scan(body, init, None, length=steps or env.episode_length)
    return total, records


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
    the evaluation stays a real branch rather than being computed every iteration. ``start`` and
    ``total`` may be traced: one compiled chunk serves every run length."""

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


def evaluate_state(algo, cfg, env: TrainEnv, state, iteration) -> jax.Array:
    """The periodic evaluation of ``state`` at ``iteration``: the mean return of
    ``cfg.eval_episodes`` fresh episodes from a key of its own."""
    key = jax.random.fold_in(jax.random.fold_in(state.key, 0xE5A1), iteration)
    act = partial(algo.act_policy, cfg, env.action_size, algo.policy_of(state))
    return run_episodes(env, act, key, cfg.eval_episodes)[0].mean()


def make_chunk(algo, cfg, env: TrainEnv, num: int):
    """(state, start_iteration, total_iterations) -> (state, metrics [num]): ``num`` iterations
    of the algorithm module ``algo`` from ``start`` in a run of ``total`` (by default the
    config's). The total is an argument, not a constant of the program: extending a run
    (``resume=RUN total_steps=N``) runs the program it compiled before, unless the algorithm's
    own arithmetic depends on the length (PPO's annealed learning rate)."""

    def chunk(state, start, total=cfg.num_iterations):
        return scan_iterations(
            partial(algo.update, cfg, env),
            partial(evaluate_state, algo, cfg, env),
            state,
            start,
            num,
            cfg.eval_every,
            total,
        )

    return chunk


def make_train(algo, cfg, env: TrainEnv):
    """train(key) -> (final state, metrics with leaves [num_iterations]) for the algorithm module
    ``algo``; seeds are added from outside (``rlbench.core.parallel.over_seeds``)."""
    chunk = make_chunk(algo, cfg, env, cfg.num_iterations)
    return lambda key: chunk(algo.init(cfg, env, key), 0)
