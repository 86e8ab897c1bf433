"""Deterministic episodes of a saved run's final policies in MJX, every seed in one program: the
MJX side of the Gymnasium check, the videos, the gait labels and robustness all start theirs
from the same keys (``episode_keys``)."""

from __future__ import annotations

import numpy as np

from rlbench.evaluation.loading import LoadedRun

EPISODE_SEED = 12345  # the key every evaluator's fresh episodes are drawn from by default


def episode_keys(trials: int, seed: int = EPISODE_SEED):
    """[trials] keys: trial s's episodes start from key s under every evaluator."""
    import jax

    return jax.random.split(jax.random.PRNGKey(seed), trials)


def _record(ts, nxt, alive) -> dict:
    """One step of a rendered or labelled episode: its reward terms, flags and the pose it
    started from (qpos/qvel where the task has them)."""
    rec = {
        "reward": nxt.reward,
        "terminated": nxt.terminated,
        "truncated": nxt.truncated,
        "alive": alive,
        **nxt.info,
    }
    data = ts.env_state.pipeline_state
    if data is not None and hasattr(data, "qpos"):
        rec["qpos"], rec["qvel"] = data.qpos, data.qvel
    return rec


def rollouts(
    run: LoadedRun, seed: int = EPISODE_SEED, max_steps: int | None = None, episodes: int = 1
):
    """``episodes`` deterministic episodes of every seed's final policy from fresh random starts,
    in one program: what the Gymnasium check (their returns), the videos and the gait labels
    (their first episode) all read, so a command computes it once.

    Returns numpy arrays [S, T, ...] of the first episode: reward, terminated, truncated, alive
    (1 up to and including the episode's last step), the INFO_KEYS terms, and qpos/qvel where the
    task has them; ``returns`` [S] and ``lengths`` [S] of the first episode; ``all_returns``
    [S, episodes].
    """
    import jax

    from rlbench.core.parallel import over_seeds
    from rlbench.training import run_episodes

    def one(policy_and_key):
        policy, key = policy_and_key
        act = lambda obs: run.act(policy, obs)
        return run_episodes(run.env, act, key, episodes, max_steps, _record)

    keys = episode_keys(run.run_cfg.trials, seed)
    returns, traj = jax.jit(over_seeds(one))((run.policy, keys))
    out = {k: np.asarray(v)[:, :, 0] for k, v in traj.items()}
    out["all_returns"] = np.asarray(returns)
    out["returns"] = out["all_returns"][:, 0]
    out["lengths"] = out["alive"].sum(1).astype(int)
    return out


def mjx_returns(run: LoadedRun, episodes: int = 10, seed: int = EPISODE_SEED) -> np.ndarray:
    """Deterministic returns of every seed's final policy in MJX: [S, episodes]."""
    return rollouts(run, seed, episodes=episodes)["all_returns"]
