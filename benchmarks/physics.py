"""Raw batched environment-step throughput: the ceiling under any training loop.

For each environment, model and batch size: compile time apart from run time, then the median
over repeats of a jitted scan of ``--steps`` batched steps with random actions (auto-reset
included, as training sees it). Writes JSON and prints a markdown table.

  python benchmarks/physics.py --small              # CPU smoke size (CI runs this)
  python benchmarks/physics.py --out benchmarks/results/physics_h100.json
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.common import environment_record, print_table  # noqa: E402


def measure(name: str, model: str, batch: int, steps: int, repeats: int) -> dict:
    import jax

    from rlbench import envs

    env = envs.TrainEnv(envs.make(name, model), 1000)

    def rollout(ts, key):
        def body(carry, _):
            ts, key = carry
            key, act_key = jax.random.split(key)
            action = jax.random.uniform(act_key, (batch, env.action_size), minval=-1, maxval=1)
            return (jax.vmap(env.step)(ts, action), key), ts.reward.sum()

        (ts, key), r = jax.lax.scan(body, (ts, key), None, length=steps)
        return ts, r.sum()

    ts = jax.jit(jax.vmap(env.reset))(jax.random.split(jax.random.PRNGKey(0), batch))
    t0 = time.perf_counter()
    fn = jax.jit(rollout).lower(ts, jax.random.PRNGKey(1)).compile()
    compile_s = time.perf_counter() - t0
    times = []
    for r in range(repeats):
        t0 = time.perf_counter()
        ts, total = fn(ts, jax.random.PRNGKey(2 + r))
        jax.block_until_ready(total)
        times.append(time.perf_counter() - t0)
    run_s = statistics.median(times)
    return {
        "env": name,
        "model": model,
        "batch": batch,
        "steps": steps,
        "compile_s": round(compile_s, 3),
        "run_s_median": run_s,
        "run_s_all": times,
        "env_steps_per_s": batch * steps / run_s,
        "latency_ms_per_step": 1000 * run_s / steps,
    }


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--small", action="store_true", help="tiny sizes for a CPU check")
    p.add_argument("--envs", default="hopper,halfcheetah")
    p.add_argument("--models", default="gymnasium,brax")
    p.add_argument("--batches", default="1,16,256,4096,32768")
    p.add_argument("--steps", type=int, default=200, help="batched steps per timed scan")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument(
        "--out", default=None, help="JSON path (default benchmarks/results/physics.json)"
    )
    args = p.parse_args(argv)
    if args.small:
        args.batches, args.steps, args.repeats = "1,2", 5, 2
        args.models, args.envs = "gymnasium", "halfcheetah"
    rows = []
    out = args.out or os.path.join(os.path.dirname(__file__), "results", "physics.json")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    header = environment_record(sys.argv)
    for name in args.envs.split(","):
        for model in args.models.split(","):
            for batch in [int(b) for b in args.batches.split(",")]:
                row = measure(name, model, batch, args.steps, args.repeats)
                rows.append(row)
                print(
                    json.dumps({k: row[k] for k in ("env", "model", "batch", "env_steps_per_s")}),
                    flush=True,
                )
                record = {**header, "results": rows}
                with open(
                    out, "w"
                ) as f:  # after every row, so a cut-off run keeps what it measured
                    json.dump(record, f, indent=2)
    print_table(
        rows,
        ["env", "model", "batch", "compile_s", "env_steps_per_s", "latency_ms_per_step"],
    )
    return record


if __name__ == "__main__":
    main()
