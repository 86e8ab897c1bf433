"""Final policies of a saved run: load them, roll them out deterministically, or score them in
Gymnasium itself.

  python -m rlbench.evaluate RUN_DIR            # MJX returns of each seed's final policy
"""

from __future__ import annotations

import argparse
import os

import numpy as np


def load_run(run_dir: str):
    """-> (run_cfg, algo_cfg, TrainEnv, batched final state) from config.yaml and the checkpoint."""
    import jax
    import yaml

    from rlbench import checkpoint, envs
    from rlbench.algos import module_for
    from rlbench.parallel import over_seeds, seed_keys
    from rlbench.run import build_configs

    with open(os.path.join(run_dir, "config.yaml")) as f:
        run_cfg, algo_cfg = build_configs(yaml.safe_load(f))
    e = run_cfg.env
    env = envs.TrainEnv(
        envs.make(e.name, e.model, e.solver_iterations or None, e.ls_iterations or None),
        e.episode_length,
    )
    mod = module_for(run_cfg.algo)
    like = jax.jit(over_seeds(lambda k: mod.init(algo_cfg, env, k)))(
        seed_keys(run_cfg.seed, run_cfg.seeds)
    )
    state, _, _, _ = checkpoint.restore(os.path.join(run_dir, "checkpoint"), like)
    return run_cfg, algo_cfg, env, state


def rollouts(run_dir: str, seed: int = 12345, max_steps: int | None = None) -> dict:
    """One deterministic episode of every seed's final policy from a fresh random start.

    Returns numpy arrays [S, T, ...]: reward, terminated, truncated, alive (1 up to and including
    the episode's last step), the INFO_KEYS terms, and qpos/qvel where the task has them; plus
    ``returns`` [S] and ``lengths`` [S].
    """
    import jax
    import jax.numpy as jnp

    from rlbench.algos import module_for
    from rlbench.parallel import over_seeds

    run_cfg, algo_cfg, env, state = load_run(run_dir)
    act = module_for(run_cfg.algo).act_deterministic
    steps = max_steps or env.episode_length

    def episode(seed_state, key):
        ts = env.reset(key)

        def body(carry, _):
            ts, alive = carry
            action = act(algo_cfg, env.action_size, seed_state, ts.obs[None])[0]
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

    keys = jax.random.split(jax.random.PRNGKey(seed), run_cfg.seeds)
    traj = jax.jit(over_seeds(lambda st_key: episode(*st_key)))((state, keys))
    out = {k: np.asarray(v) for k, v in traj.items()}
    out["returns"] = (out["reward"] * out["alive"]).sum(1)
    out["lengths"] = out["alive"].sum(1).astype(int)
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description="Score each seed's final policy of a run.")
    p.add_argument("run_dir")
    p.add_argument("--seed", type=int, default=12345, help="key for the fresh initial states")
    args = p.parse_args(argv)
    r = rollouts(args.run_dir, args.seed)
    for s, (ret, n) in enumerate(zip(r["returns"], r["lengths"], strict=True)):
        print(f"seed {s}: return {ret:.1f} over {n} steps")
    print(f"mean {r['returns'].mean():.1f} ± {r['returns'].std():.1f}")


if __name__ == "__main__":
    main()
