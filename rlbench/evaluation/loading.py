"""A saved run read once for playing its policies: its configs, environment, algorithm module
and every seed's final policy, from ``policy.msgpack`` (acting parameters alone) or, where that
is missing, the checkpoint. Observation normalisation is part of the policy, so every player
sees exactly the transform training used. A missing, empty or damaged input is a RunFileError
naming the file."""

from __future__ import annotations

import dataclasses
import os

from rlbench.storage import layout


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

    from rlbench import envs
    from rlbench.config import ConfigError, algorithms, build_configs
    from rlbench.storage import checkpoint, results
    from rlbench.training.trials import state_like

    try:
        run_cfg, algo_cfg = build_configs(results.read_config(run_dir))
    except ConfigError as e:
        raise results.RunFileError(f"{os.path.join(run_dir, layout.CONFIG)}: {e}") from None
    env = envs.from_config(run_cfg.env)
    algo = algorithms()[run_cfg.algo].load()
    # only the state's structure, shapes and dtypes are needed to read the file into
    like = state_like(algo, algo_cfg, env, run_cfg)
    if os.path.exists(os.path.join(run_dir, layout.POLICY)):
        policy = results.read_policy(run_dir, algo.policy_of(like))
    elif checkpoint.exists(os.path.join(run_dir, layout.CHECKPOINT)):
        state, _, _, _ = checkpoint.restore(os.path.join(run_dir, layout.CHECKPOINT), like)
        policy = algo.policy_of(state)
    else:
        raise results.RunFileError(
            f"{os.path.join(run_dir, layout.POLICY)}: no such file (and no checkpoint)"
        )
    return LoadedRun(run_dir, run_cfg, algo_cfg, env, algo, jax.tree.map(jax.numpy.asarray, policy))
