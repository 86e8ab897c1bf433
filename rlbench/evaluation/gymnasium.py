"""A saved run's final policies in Gymnasium's own Hopper-v4 / HalfCheetah-v4 / Walker2d-v4 /
Ant-v4 on CPU MuJoCo, beside their MJX returns: the episodes (``gymnasium_returns``, in worker
processes where asked), the first episode of every seed kept for videos and gait labels
(``EPISODES_FILE``), and the comparison with its tolerance (``gymnasium_check``)."""

from __future__ import annotations

import os
import time

import numpy as np

from rlbench.evaluation.loading import LoadedRun, load_run
from rlbench.evaluation.rollouts import EPISODE_SEED, mjx_returns
from rlbench.storage import layout

# A policy trained in MJX should score within this fraction of its MJX return in Gymnasium ...
TRANSFER_TOLERANCE = 0.10
# ... measured against at least this return: a seed whose MJX return is nearer zero than this
# (a quick run, a policy that learned nothing) is compared by its absolute gap, at most
# TRANSFER_TOLERANCE * NEAR_ZERO, since a relative gap of two numbers near zero means nothing.
NEAR_ZERO = 100.0


def gymnasium_returns(
    run: LoadedRun, episodes: int = 10, seed: int = EPISODE_SEED, say=None, workers=1
):
    """Every seed's final policy in Gymnasium's own environment on CPU MuJoCo:
    (returns [S, E], lengths [S, E], first) where ``first`` holds each seed's first episode as
    ``rollouts`` does (qpos, qvel, x_velocity, torso_angle, terminated, alive: [S, T, ...];
    returns, lengths: [S]), so that videos and gait labels can show the episode Gymnasium played;
    ``say(line)`` after each seed. ``workers`` > 1 plays the seeds in that many processes.

    Episodes end as Gymnasium ends them (termination, or its 1000-step TimeLimit), or at the run's
    own time limit where that is shorter, as in MJX.
    """
    from rlbench import envs

    name = run.run_cfg.env.name
    if name not in envs.GYMNASIUM_IDS:
        raise ValueError(
            f"env.name={name!r} has no Gymnasium counterpart; one of {list(envs.GYMNASIUM_IDS)}"
        )
    seeds = run.run_cfg.trials
    returns = np.zeros((seeds, episodes))
    lengths = np.zeros((seeds, episodes), int)
    firsts = [None] * seeds

    def done(s, played, t0):
        returns[s], lengths[s], firsts[s] = played
        if say:
            say(
                f"seed {s + 1}/{seeds}: Gymnasium {returns[s].mean():,.1f} ± "
                f"{returns[s].std():,.1f} over {episodes} episodes "
                f"({time.perf_counter() - t0:.0f} s)"
            )

    t0 = time.perf_counter()
    if workers > 1 and seeds > 1:
        import concurrent.futures
        import multiprocessing

        from rlbench.runtime.processes import die_with_parent

        with concurrent.futures.ProcessPoolExecutor(
            min(workers, seeds), multiprocessing.get_context("spawn"), die_with_parent
        ) as pool:
            futures = {
                pool.submit(_play_in_worker, run.run_dir, s, episodes, seed): s
                for s in range(seeds)
            }
            for f in concurrent.futures.as_completed(futures):
                done(futures[f], f.result(), t0)
    else:
        for s in range(seeds):
            t_seed = time.perf_counter()
            done(s, play_seed(run, s, episodes, seed), t_seed)
    first = {k: [f[k] for f in firsts] for k in firsts[0]}
    T = max(len(x) for x in first["x_velocity"])
    pad = lambda x: np.concatenate([x, np.repeat(x[-1:], T - len(x), 0)])  # hold the last pose
    out = {k: np.stack([pad(x) for x in v]) for k, v in first.items()}
    out["lengths"] = lengths[:, 0]
    out["returns"] = returns[:, 0]
    out["alive"] = (np.arange(T)[None] < out["lengths"][:, None]).astype(float)
    return returns, lengths, out


def play_seed(run: LoadedRun, s: int, episodes: int, seed: int, perturb=None, observe=None):
    """Seed ``s``'s final policy for ``episodes`` Gymnasium episodes (reset seeds
    ``seed + 1000 s + e``): (returns [E], lengths [E], its first episode's records).
    ``perturb(model)`` changes the environment's ``mjModel`` in place first, and the policy acts
    on ``observe(obs)`` where given (``benchmarks/robustness_gymnasium.py``)."""
    import gymnasium as gym
    import jax
    import jax.numpy as jnp

    from rlbench import envs

    act = jax.jit(lambda p, obs: run.act(p, obs[None])[0])
    limit = run.run_cfg.env.episode_length
    p = jax.tree.map(lambda x: x[s], run.policy)
    g = gym.make(envs.GYMNASIUM_IDS[run.run_cfg.env.name])
    if perturb is not None:
        perturb(g.unwrapped.model)
    returns, lengths, first = np.zeros(episodes), np.zeros(episodes, int), None
    for e in range(episodes):
        obs, _ = g.reset(seed=seed + 1000 * s + e)
        total, done, t = 0.0, False, 0
        rec = {k: [] for k in ("qpos", "qvel", "x_velocity", "torso_angle", "terminated")}
        while not done:
            data = g.unwrapped.data
            rec["qpos"].append(data.qpos.copy())
            rec["qvel"].append(data.qvel.copy())
            seen = obs if observe is None else observe(obs)
            action = np.asarray(act(p, jnp.asarray(seen, jnp.float32)), np.float64)
            obs, reward, terminated, truncated, info = g.step(action)
            rec["x_velocity"].append(info.get("x_velocity", 0.0))
            rec["torso_angle"].append(g.unwrapped.data.qpos[2])
            rec["terminated"].append(float(terminated))
            total += float(reward)
            t += 1
            done = terminated or truncated or t >= limit
        returns[e], lengths[e] = total, t
        if e == 0:
            first = {k: np.asarray(v) for k, v in rec.items()}
    g.close()
    return returns, lengths, first


_WORKER_RUN: dict = {}


def _play_in_worker(run_dir: str, s: int, episodes: int, seed: int):
    """``play_seed`` in a worker process, which loads the run once."""
    from rlbench.runtime import cache
    from rlbench.runtime.noise import quiet

    if run_dir not in _WORKER_RUN:
        quiet()
        cache.enable()
        _WORKER_RUN[run_dir] = load_run(run_dir)
    return play_seed(_WORKER_RUN[run_dir], s, episodes, seed)


EPISODES_FILE = layout.EPISODES  # the first Gymnasium episode of every seed


def write_episodes(run_dir: str, first: dict) -> None:
    """The first Gymnasium episode of each seed (``gymnasium_returns``'s ``first``), for the
    videos and the report's gait labels, which then show the episodes Gymnasium played."""
    import io

    from rlbench.storage import results

    buf = io.BytesIO()
    np.savez_compressed(buf, **{k: np.asarray(v) for k, v in first.items()})
    results.atomic_write_bytes(os.path.join(run_dir, EPISODES_FILE), buf.getvalue())


def read_episodes(run_dir: str) -> dict:
    """``write_episodes``'s arrays; RunFileError naming the file where it is missing or damaged."""
    import zipfile

    from rlbench.storage import results

    path = os.path.join(run_dir, EPISODES_FILE)
    if not os.path.exists(path):
        raise results.RunFileError(
            f"{path}: no such file (python -m rlbench.evaluate {run_dir} --gymnasium writes it)"
        )
    try:
        with np.load(path) as f:
            return {k: f[k] for k in f.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as e:
        raise results.RunFileError(f"{path}: not a readable episodes file ({e})") from None


def compare(mjx: np.ndarray, gym_: np.ndarray, tolerance: float = TRANSFER_TOLERANCE) -> dict:
    """Per-seed means of both [S, E] arrays, their gap (relative, or absolute against NEAR_ZERO
    where the MJX return is near zero), and whether each is within tolerance."""
    m, g = mjx.mean(1), gym_.mean(1)
    absolute = np.abs(m) < NEAR_ZERO
    gap = np.abs(g - m) / np.where(absolute, NEAR_ZERO, np.abs(m))
    return {
        "mjx_mean_per_seed": m.tolist(),
        "gymnasium_mean_per_seed": g.tolist(),
        "gymnasium_std_per_seed": gym_.std(1).tolist(),
        "relative_gap_per_seed": gap.tolist(),
        "gap_is_absolute_per_seed": absolute.tolist(),
        "within_tolerance_per_seed": (gap <= tolerance).tolist(),
        "tolerance": tolerance,
        "near_zero": NEAR_ZERO,
        "mjx_mean": float(m.mean()),
        "mjx_std": float(m.std()),
        "gymnasium_mean": float(g.mean()),
        "gymnasium_std": float(g.std()),
    }


def gap_text(report: dict, s: int) -> str:
    """One seed's gap as the tables print it: a percentage, or the absolute difference."""
    if report.get("gap_is_absolute_per_seed", [False] * (s + 1))[s]:
        diff = report["gymnasium_mean_per_seed"][s] - report["mjx_mean_per_seed"][s]
        return f"{abs(diff):.1f} (absolute; near zero)"
    return f"{100 * report['relative_gap_per_seed'][s]:.1f}%"


def gymnasium_check(run: LoadedRun, episodes: int, seed: int, say=print, mjx=None, workers=1):
    """MJX and Gymnasium returns side by side, written to the run's gymnasium_eval.json, and
    each seed's first Gymnasium episode to its gymnasium_episodes.npz: ``episodes`` MJX episodes
    per seed, or ``mjx`` ([S, k] returns) where the caller has them (a study takes each seed's
    final evaluation in training). -> (report, the first Gymnasium episode of every seed, as
    ``gymnasium_returns`` gives it)."""
    from rlbench.storage import results

    source = "training's final evaluation" if mjx is not None else f"{episodes} episodes per seed"
    if mjx is None:
        say(f"MJX: {episodes} episodes per seed ...")
        mjx = mjx_returns(run, episodes, seed)
    say(f"Gymnasium: {episodes} episodes per seed ...")
    gym_, lengths, first = gymnasium_returns(run, episodes, seed, say, workers)
    report = {
        "episodes": episodes,
        "mjx_source": source,
        "mjx_returns": np.asarray(mjx).tolist(),
        "gymnasium_returns": gym_.tolist(),
        "gymnasium_lengths": lengths.tolist(),
        **compare(np.asarray(mjx, float), gym_),
    }
    write_episodes(run.run_dir, first)
    results.write_json(os.path.join(run.run_dir, layout.GYMNASIUM_EVAL), report)
    return report, first


def first_episodes(run_dir: str) -> dict:
    """Each seed's first evaluation episode, for the videos and the gait labels: the episodes
    the run's Gymnasium check played where it saved them (``EPISODES_FILE``), else one fresh
    deterministic MJX episode per seed (``rollouts``)."""
    from rlbench.evaluation.rollouts import rollouts

    if os.path.exists(os.path.join(run_dir, EPISODES_FILE)):
        return read_episodes(run_dir)
    return rollouts(load_run(run_dir))
