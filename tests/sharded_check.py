"""Run by test_sharding.py in a fresh process that sees 4 CPU devices (XLA_FLAGS must be set before
JAX starts, so it cannot run inside the pytest process). Prints one JSON line of findings."""

import json
import os
import sys

import jax
import numpy as np

from rlbench.algos.ppo import PPOConfig
from rlbench.algos.sac import SACConfig
from rlbench.config import ConfigError, EnvConfig, RunConfig
from rlbench.core.parallel import SeedSharding
from rlbench.storage import results
from rlbench.training.launch import run_one

CFGS = {
    "ppo": PPOConfig(
        total_steps=2048,
        num_envs=4,
        rollout_steps=64,
        num_minibatches=4,
        num_epochs=2,
        eval_every=4,
        eval_episodes=2,
    ),
    "sac": SACConfig(
        total_steps=1200,
        num_envs=2,
        batch_size=32,
        buffer_size=2000,
        warmup_steps=200,
        log_every=200,
        eval_every=3,
        eval_episodes=2,
        actor_hidden=(16, 16),
        critic_hidden=(16, 16),
    ),
}


def main(out_dir):
    found = {"device_count": jax.device_count()}
    for algo, cfg in CFGS.items():
        for devices in (1, 4):
            run_cfg = RunConfig(
                algo=algo, seeds=4, devices=devices, env=EnvConfig(name="pointmass")
            )
            run_one(run_cfg, cfg, os.path.join(out_dir, f"{algo}_{devices}"), False, "sharded")
        a = results.read_metrics(os.path.join(out_dir, f"{algo}_1"))
        b = results.read_metrics(os.path.join(out_dir, f"{algo}_4"))
        found[algo] = {
            "keys_equal": sorted(a) == sorted(b),
            "shapes": {k: [list(a[k].shape), list(b[k].shape)] for k in a},
            "summary_keys_equal": sorted(results.read_summary(os.path.join(out_dir, f"{algo}_1")))
            == sorted(results.read_summary(os.path.join(out_dir, f"{algo}_4"))),
            "seed_devices": results.read_summary(os.path.join(out_dir, f"{algo}_4"))["device"][
                "seed_devices"
            ],
            "metrics_1": {k: np.nan_to_num(a[k], nan=-1e9).tolist() for k in a},
            "metrics_4": {k: np.nan_to_num(b[k], nan=-1e9).tolist() for k in b},
        }
    placement = SeedSharding.create("all", 4)
    x = placement.put(np.arange(8.0).reshape(4, 2))
    found["shards"] = sorted(len(s.data) for s in x.addressable_shards)
    found["shard_devices"] = len(x.sharding.device_set)
    try:
        run_one(
            RunConfig(algo="ppo", seeds=6, env=EnvConfig(name="pointmass")),
            CFGS["ppo"],
            os.path.join(out_dir, "bad"),
            False,
            "sharded",
        )
        found["uneven_error"] = None
    except ConfigError as e:
        found["uneven_error"] = str(e)
    found["bad_dir_created"] = os.path.exists(os.path.join(out_dir, "bad"))
    print("FOUND " + json.dumps(found))


if __name__ == "__main__":
    main(sys.argv[1])
