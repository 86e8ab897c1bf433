"""Final policies of a saved run: load them, roll them out deterministically in MJX, or score them
in Gymnasium's own Hopper-v4 / HalfCheetah-v4 on CPU MuJoCo.

  python -m rlbench.evaluate RUN_DIR                # MJX returns of each seed's final policy
  python -m rlbench.evaluate RUN_DIR --gymnasium    # ... and Gymnasium's, side by side (10 episodes)

The policy comes from the run's ``policy.msgpack`` (acting parameters alone) or, where that is
missing, from the full checkpoint. Observation normalisation is part of the policy, so Gymnasium
sees exactly the transform training used.
"""

from __future__ import annotations

import argparse
import json
import os

import numpy as np

# A policy trained in MJX should score within this fraction of its MJX return in Gymnasium.
TRANSFER_TOLERANCE = 0.10


def load_run(run_dir: str):
    """-> (run_cfg, algo_cfg, TrainEnv, batched policy [S, ...]) from config.yaml and the policy
    file (or the checkpoint where the policy file is missing)."""
    import jax
    import yaml

    from rlbench import checkpoint, envs, results
    from rlbench.algos import module_for
    from rlbench.parallel import over_seeds, seed_keys
    from rlbench.run import build_configs

    with open(os.path.join(run_dir, "config.yaml")) as f:
        run_cfg, algo_cfg = build_configs(yaml.safe_load(f))
    env = envs.from_config(run_cfg.env)
    mod = module_for(run_cfg.algo)
    # Only the state's structure, shapes and dtypes are needed to read the file into: trace the
    # initialisation, do not compile and run it.
    like = jax.eval_shape(
        over_seeds(lambda k: mod.init(algo_cfg, env, k)), seed_keys(run_cfg.seed, run_cfg.seeds)
    )
    if os.path.exists(os.path.join(run_dir, results.POLICY_FILE)):
        policy = results.read_policy(run_dir, mod.policy_of(like))
    else:
        state, _, _, _ = checkpoint.restore(os.path.join(run_dir, "checkpoint"), like)
        policy = mod.policy_of(state)
    policy = jax.tree.map(jax.numpy.asarray, policy)
    return run_cfg, algo_cfg, env, policy


def _episode_fn(algo_cfg, env, act, steps):
    """(policy of one seed, key) -> one deterministic episode's records [T, ...]."""
    import jax
    import jax.numpy as jnp

    def episode(policy, key):
        ts = env.reset(key)

        def body(carry, _):
            ts, alive = carry
            action = act(algo_cfg, env.action_size, policy, ts.obs[None])[0]
            nxt = env.step(ts, action)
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
            return (nxt, alive * (1.0 - nxt.done)), rec

        _, traj = jax.lax.scan(body, (ts, jnp.float32(1.0)), None, length=steps)
        return traj

    return episode


def rollouts(run_dir: str, seed: int = 12345, max_steps: int | None = None) -> dict:
    """One deterministic episode of every seed's final policy from a fresh random start.

    Returns numpy arrays [S, T, ...]: reward, terminated, truncated, alive (1 up to and including
    the episode's last step), the INFO_KEYS terms, and qpos/qvel where the task has them; plus
    ``returns`` [S] and ``lengths`` [S].
    """
    import jax

    from rlbench.algos import module_for
    from rlbench.parallel import over_seeds

    run_cfg, algo_cfg, env, policy = load_run(run_dir)
    episode = _episode_fn(
        algo_cfg, env, module_for(run_cfg.algo).act_policy, max_steps or env.episode_length
    )
    keys = jax.random.split(jax.random.PRNGKey(seed), run_cfg.seeds)
    traj = jax.jit(over_seeds(lambda pk: episode(*pk)))((policy, keys))
    out = {k: np.asarray(v) for k, v in traj.items()}
    out["returns"] = (out["reward"] * out["alive"]).sum(1)
    out["lengths"] = out["alive"].sum(1).astype(int)
    return out


def mjx_returns(run_dir: str, episodes: int = 10, seed: int = 12345) -> np.ndarray:
    """Deterministic returns of every seed's final policy in MJX: [S, episodes]."""
    import jax

    from rlbench.algos import module_for
    from rlbench.parallel import over_seeds

    run_cfg, algo_cfg, env, policy = load_run(run_dir)
    episode = _episode_fn(algo_cfg, env, module_for(run_cfg.algo).act_policy, env.episode_length)

    def seed_returns(policy_and_key):
        policy, key = policy_and_key
        traj = jax.vmap(lambda k: episode(policy, k))(jax.random.split(key, episodes))
        return (traj["reward"] * traj["alive"]).sum(-1)

    keys = jax.random.split(jax.random.PRNGKey(seed), run_cfg.seeds)
    return np.asarray(jax.jit(over_seeds(seed_returns))((policy, keys)))


def gymnasium_returns(run_dir: str, episodes: int = 10, seed: int = 12345) -> np.ndarray:
    """Every seed's final policy in Gymnasium's own environment on CPU MuJoCo: returns [S, E].

    Episodes end as Gymnasium ends them (termination, or its 1000-step TimeLimit), or at the run's
    own time limit where that is shorter, as in MJX.
    """
    import gymnasium as gym
    import jax
    import jax.numpy as jnp

    from rlbench import envs
    from rlbench.algos import module_for

    run_cfg, algo_cfg, env, policy = load_run(run_dir)
    name = run_cfg.env.name
    if name not in envs.GYMNASIUM_IDS:
        raise ValueError(
            f"env.name={name!r} has no Gymnasium counterpart; one of {list(envs.GYMNASIUM_IDS)}"
        )
    act_policy = module_for(run_cfg.algo).act_policy
    act = jax.jit(lambda p, obs: act_policy(algo_cfg, env.action_size, p, obs[None])[0])
    out = np.zeros((run_cfg.seeds, episodes))
    for s in range(run_cfg.seeds):
        p = jax.tree.map(lambda x, s=s: x[s], policy)
        g = gym.make(envs.GYMNASIUM_IDS[name])
        for e in range(episodes):
            obs, _ = g.reset(seed=seed + 1000 * s + e)
            total, done, t = 0.0, False, 0
            while not done:
                action = np.asarray(act(p, jnp.asarray(obs, jnp.float32)), np.float64)
                obs, reward, terminated, truncated, _ = g.step(action)
                total += float(reward)
                t += 1
                done = terminated or truncated or t >= run_cfg.env.episode_length
            out[s, e] = total
        g.close()
    return out


def compare(mjx: np.ndarray, gym_: np.ndarray, tolerance: float = TRANSFER_TOLERANCE) -> dict:
    """Per-seed means of both [S, E] arrays, their ratio, and whether each is within tolerance."""
    m, g = mjx.mean(1), gym_.mean(1)
    gap = np.abs(g - m) / np.maximum(np.abs(m), 1e-9)
    return {
        "mjx_mean_per_seed": m.tolist(),
        "gymnasium_mean_per_seed": g.tolist(),
        "gymnasium_std_per_seed": gym_.std(1).tolist(),
        "relative_gap_per_seed": gap.tolist(),
        "within_tolerance_per_seed": (gap <= tolerance).tolist(),
        "tolerance": tolerance,
        "mjx_mean": float(m.mean()),
        "mjx_std": float(m.std()),
        "gymnasium_mean": float(g.mean()),
        "gymnasium_std": float(g.std()),
    }


def main(argv=None):
    from rlbench import results

    p = argparse.ArgumentParser(description="Score each seed's final policy of a run.")
    p.add_argument("run_dir")
    p.add_argument("--seed", type=int, default=12345, help="key for the fresh initial states")
    p.add_argument("--episodes", type=int, default=10, help="episodes per seed")
    p.add_argument(
        "--gymnasium",
        action="store_true",
        help="also run each policy in Gymnasium's own v4 environment on CPU MuJoCo",
    )
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error(f"--episodes must be >= 1, got {args.episodes}")
    if not os.path.exists(os.path.join(args.run_dir, "config.yaml")):
        p.error(f"{args.run_dir} is not a run directory (no config.yaml)")
    if args.gymnasium:
        import yaml

        from rlbench.envs import GYMNASIUM_IDS

        with open(os.path.join(args.run_dir, "config.yaml")) as f:
            name = yaml.safe_load(f)["env"]["name"]
        if name not in GYMNASIUM_IDS:
            p.error(
                f"--gymnasium: env.name={name!r} has no Gymnasium counterpart; it needs one "
                f"of {list(GYMNASIUM_IDS)}"
            )
    mjx = mjx_returns(args.run_dir, args.episodes, args.seed)
    if not args.gymnasium:
        for s, row in enumerate(mjx):
            print(f"seed {s}: MJX return {row.mean():.1f} ± {row.std():.1f} ({args.episodes} ep)")
        print(f"mean {mjx.mean(1).mean():.1f} ± {mjx.mean(1).std():.1f}")
        return {"mjx_returns": mjx.tolist()}
    gym_ = gymnasium_returns(args.run_dir, args.episodes, args.seed)
    report = {
        "episodes": args.episodes,
        "mjx_returns": mjx.tolist(),
        "gymnasium_returns": gym_.tolist(),
        **compare(mjx, gym_),
    }
    results.write_json(os.path.join(args.run_dir, "gymnasium_eval.json"), report)
    print("| seed | MJX | Gymnasium | gap | within 10% |")
    print("|---|---|---|---|---|")
    for s in range(mjx.shape[0]):
        print(
            f"| {s} | {report['mjx_mean_per_seed'][s]:.1f} | "
            f"{report['gymnasium_mean_per_seed'][s]:.1f} ± {report['gymnasium_std_per_seed'][s]:.1f}"
            f" | {100 * report['relative_gap_per_seed'][s]:.1f}% | "
            f"{'yes' if report['within_tolerance_per_seed'][s] else 'NO'} |"
        )
    print(
        f"| all | {report['mjx_mean']:.1f} ± {report['mjx_std']:.1f} | "
        f"{report['gymnasium_mean']:.1f} ± {report['gymnasium_std']:.1f} | | |"
    )
    print(json.dumps({"written": os.path.join(args.run_dir, "gymnasium_eval.json")}))
    return report


if __name__ == "__main__":
    main()
