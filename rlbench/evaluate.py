"""Final policies of a saved run: load them, roll them out deterministically in MJX, or score them
in Gymnasium's own Hopper-v4 / HalfCheetah-v4 on CPU MuJoCo.

  python -m rlbench.evaluate RUN_DIR                # MJX returns of each seed's final policy
  python -m rlbench.evaluate RUN_DIR --gymnasium    # ... and Gymnasium's, side by side (10 episodes)

The policy comes from the run's ``policy.msgpack`` (acting parameters alone) or, where that is
missing, from the full checkpoint. Observation normalisation is part of the policy, so Gymnasium
sees exactly the transform training used. Every missing, empty or damaged input is one line
naming the file.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time

import numpy as np

# A policy trained in MJX should score within this fraction of its MJX return in Gymnasium ...
TRANSFER_TOLERANCE = 0.10
# ... measured against at least this return: a seed whose MJX return is nearer zero than this
# (a quick run, a policy that learned nothing) is compared by its absolute gap, at most
# TRANSFER_TOLERANCE * NEAR_ZERO, since a relative gap of two numbers near zero means nothing.
NEAR_ZERO = 100.0


@dataclasses.dataclass
class LoadedRun:
    """A saved run, read once: its configs, environment, algorithm module and final policies."""

    run_dir: str
    run_cfg: object
    algo_cfg: object
    env: object
    algo: object
    policy: object  # leaves [S, ...]

    def act(self, policy, obs):
        """obs [N, D] -> deterministic actions [N, A] of one seed's ``policy``."""
        return self.algo.act_policy(self.algo_cfg, self.env.action_size, policy, obs)


def load_run(run_dir: str) -> LoadedRun:
    """A run directory's config.yaml and policy file (or checkpoint where the policy file is
    missing); RunFileError naming the file that is missing, damaged or of another run."""
    import jax

    from rlbench import checkpoint, envs, results
    from rlbench.config import ConfigError, algorithms, build_configs
    from rlbench.sweep import state_like

    try:
        run_cfg, algo_cfg = build_configs(results.read_config(run_dir))
    except ConfigError as e:
        raise results.RunFileError(f"{os.path.join(run_dir, 'config.yaml')}: {e}") from None
    env = envs.from_config(run_cfg.env)
    algo = algorithms()[run_cfg.algo].load()
    # only the state's structure, shapes and dtypes are needed to read the file into
    like = state_like(algo, algo_cfg, env, run_cfg)
    if os.path.exists(os.path.join(run_dir, results.POLICY_FILE)):
        policy = results.read_policy(run_dir, algo.policy_of(like))
    elif checkpoint.exists(os.path.join(run_dir, "checkpoint")):
        state, _, _, _ = checkpoint.restore(os.path.join(run_dir, "checkpoint"), like)
        policy = algo.policy_of(state)
    else:
        raise results.RunFileError(
            f"{os.path.join(run_dir, results.POLICY_FILE)}: no such file (and no checkpoint)"
        )
    return LoadedRun(run_dir, run_cfg, algo_cfg, env, algo, jax.tree.map(jax.numpy.asarray, policy))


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


def rollouts(run: LoadedRun, seed: int = 12345, max_steps: int | None = None, episodes: int = 1):
    """``episodes`` deterministic episodes of every seed's final policy from fresh random starts,
    in one program: what the Gymnasium check (their returns), the videos and the gait labels
    (their first episode) all read, so a command computes it once.

    Returns numpy arrays [S, T, ...] of the first episode: reward, terminated, truncated, alive
    (1 up to and including the episode's last step), the INFO_KEYS terms, and qpos/qvel where the
    task has them; ``returns`` [S] and ``lengths`` [S] of the first episode; ``all_returns``
    [S, episodes].
    """
    import jax

    from rlbench.parallel import over_seeds
    from rlbench.training import run_episodes

    def one(policy_and_key):
        policy, key = policy_and_key
        act = lambda obs: run.act(policy, obs)
        return run_episodes(run.env, act, key, episodes, max_steps, _record)

    keys = jax.random.split(jax.random.PRNGKey(seed), run.run_cfg.trials)
    returns, traj = jax.jit(over_seeds(one))((run.policy, keys))
    out = {k: np.asarray(v)[:, :, 0] for k, v in traj.items()}
    out["all_returns"] = np.asarray(returns)
    out["returns"] = out["all_returns"][:, 0]
    out["lengths"] = out["alive"].sum(1).astype(int)
    return out


def mjx_returns(run: LoadedRun, episodes: int = 10, seed: int = 12345) -> np.ndarray:
    """Deterministic returns of every seed's final policy in MJX: [S, episodes]."""
    return rollouts(run, seed, episodes=episodes)["all_returns"]


def gymnasium_returns(run: LoadedRun, episodes: int = 10, seed: int = 12345, say=None, workers=1):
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

        from rlbench.jobs import die_with_parent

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
    from rlbench.console import quiet

    if run_dir not in _WORKER_RUN:
        quiet()
        _WORKER_RUN[run_dir] = load_run(run_dir)
    return play_seed(_WORKER_RUN[run_dir], s, episodes, seed)


EPISODES_FILE = "gymnasium_episodes.npz"  # the first Gymnasium episode of every seed


def write_episodes(run_dir: str, first: dict) -> None:
    """The first Gymnasium episode of each seed (``gymnasium_returns``'s ``first``), for the
    videos and the report's gait labels, which then show the episodes Gymnasium played."""
    import io

    from rlbench import results

    buf = io.BytesIO()
    np.savez_compressed(buf, **{k: np.asarray(v) for k, v in first.items()})
    results.atomic_write_bytes(os.path.join(run_dir, EPISODES_FILE), buf.getvalue())


def read_episodes(run_dir: str) -> dict:
    """``write_episodes``'s arrays; RunFileError naming the file where it is missing or damaged."""
    import zipfile

    from rlbench import results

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
    from rlbench import results

    source = "training's final evaluation" if mjx is not None else f"{episodes} episodes per seed"
    if mjx is None:
        say(f"MJX: {episodes} episodes per seed ...")
        mjx = mjx_returns(run, episodes, seed)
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
    results.write_json(os.path.join(run.run_dir, "gymnasium_eval.json"), report)
    return report, first


def main(argv=None):
    from rlbench.console import quiet

    p = argparse.ArgumentParser(description="Score each seed's final policy of a run.")
    p.add_argument("run_dir")
    p.add_argument("--seed", type=int, default=12345, help="key for the fresh initial states")
    p.add_argument("--episodes", type=int, default=10, help="episodes per seed")
    p.add_argument(
        "--gymnasium",
        action="store_true",
        help="also run each policy in Gymnasium's own v4 environment on CPU MuJoCo",
    )
    p.add_argument(
        "--mjx-from-summary",
        action="store_true",
        help="with --gymnasium: compare with each seed's final evaluation in training "
        "(summary.json) instead of fresh MJX episodes",
    )
    p.add_argument("--workers", type=int, default=1, help="processes playing the seeds")
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error(f"--episodes must be >= 1, got {args.episodes}")
    if args.workers < 1:
        p.error(f"--workers must be >= 1, got {args.workers}")
    from rlbench.console import interruptible

    quiet()
    return interruptible(_evaluate, p, args, name="rlbench.evaluate")


def _evaluate(p, args):
    from rlbench import results

    try:
        cfg = results.read_config(args.run_dir)
        from rlbench.envs import GYMNASIUM_IDS

        name = (cfg.get("env") or {}).get("name")
        if args.gymnasium and name not in GYMNASIUM_IDS:
            p.error(
                f"--gymnasium: env.name={name!r} has no Gymnasium counterpart; it needs one "
                f"of {list(GYMNASIUM_IDS)}"
            )
        run = load_run(args.run_dir)
    except results.RunFileError as e:
        print(f"rlbench.evaluate: {e}", file=sys.stderr)
        sys.exit(2)
    say = lambda line: print(f"[rlbench.evaluate] {line}", file=sys.stderr, flush=True)
    if not args.gymnasium:
        mjx = mjx_returns(run, args.episodes, args.seed)
        for s, row in enumerate(mjx):
            print(f"seed {s}: MJX return {row.mean():.1f} ± {row.std():.1f} ({args.episodes} ep)")
        print(f"mean {mjx.mean(1).mean():.1f} ± {mjx.mean(1).std():.1f}")
        return {"mjx_returns": mjx.tolist()}
    mjx = None
    if args.mjx_from_summary:
        summary = results.read_summary(args.run_dir)
        if summary["final_return_mean"] is None:
            print(f"rlbench.evaluate: {args.run_dir}: every seed diverged; nothing to check")
            sys.exit(3)
        mjx = np.asarray(summary["final_return_per_seed"], float)[:, None]
    report, _ = gymnasium_check(run, args.episodes, args.seed, say, mjx, args.workers)
    print("| seed | MJX | Gymnasium | gap | within tolerance |")
    print("|---|---|---|---|---|")
    for s in range(len(report["mjx_mean_per_seed"])):
        print(
            f"| {s} | {report['mjx_mean_per_seed'][s]:.1f} | "
            f"{report['gymnasium_mean_per_seed'][s]:.1f} ± {report['gymnasium_std_per_seed'][s]:.1f}"
            f" | {gap_text(report, s)} | "
            f"{'yes' if report['within_tolerance_per_seed'][s] else 'NO'} |"
        )
    print(
        f"| all | {report['mjx_mean']:.1f} ± {report['mjx_std']:.1f} | "
        f"{report['gymnasium_mean']:.1f} ± {report['gymnasium_std']:.1f} | | |"
    )
    print(f"written: {os.path.join(args.run_dir, 'gymnasium_eval.json')}")
    return report


if __name__ == "__main__":
    main()
