"""Raw batched environment-step throughput: the ceiling under any training loop.

For each environment, model and batch size: compile time apart from run time, then the median
over repeats of a jitted scan of ``--steps`` batched steps with random actions (auto-reset
included, as training sees it). Writes JSON and prints a markdown table.

The batch sizes of one environment and model are compiled together, ``--compile-workers`` at a
time in threads (XLA compiles outside the GIL, and a GPU host's cores are otherwise idle), then
each is timed alone on the device with nothing compiling beside it. A row's ``compile_s`` is its
own compile wall-clock measured while others compiled beside it, so it is an upper bound on a
lone compile; ``compile_wall_s`` in the header is the total of the compile phases.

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
from concurrent.futures import ThreadPoolExecutor

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.common import environment_record, print_table  # noqa: E402
from rlbench.envs import RK4_STEPS  # noqa: E402 - plain data: imports neither JAX nor MuJoCo


def parse_solver(spec: str) -> tuple[int | None, int | None]:
    """``default`` -> the model file's solver settings; ``4x8`` -> 4 solver and 8 line-search
    iterations."""
    if spec == "default":
        return None, None
    try:
        it, ls = (int(v) for v in spec.split("x"))
    except ValueError:
        raise SystemExit(
            f"--solvers: '{spec}' is neither 'default' nor ITERxLS (e.g. 4x8)"
        ) from None
    return it, ls


def build(
    name: str, model: str, batch: int, steps: int, solver: str = "default", rk4: str = "rolled"
):
    """(compiled scan of `steps` batched steps, batched reset, seconds the compile took); rk4:
    an RK4 body's stages in one rolled loop (``rolled``, rlbench's step) or ``mjx.step``'s."""
    import jax

    from rlbench import envs

    env = envs.TrainEnv(envs.make(name, model, *parse_solver(solver), rk4), 1000)

    def rollout(ts, key):
        def body(carry, _):
            ts, key = carry
            key, act_key = jax.random.split(key)
            action = jax.random.uniform(act_key, (batch, env.action_size), minval=-1, maxval=1)
            return (jax.vmap(env.step)(ts, action), key), ts.reward.sum()

        (ts, key), r = jax.lax.scan(body, (ts, key), None, length=steps)
        return ts, r.sum()

    reset = jax.jit(jax.vmap(env.reset))
    keys = jax.random.split(jax.random.PRNGKey(0), batch)
    ts_shape = jax.eval_shape(reset, keys)
    t0 = time.perf_counter()
    fn = jax.jit(rollout).lower(ts_shape, jax.random.PRNGKey(1)).compile()
    return fn, (reset, keys), time.perf_counter() - t0


def time_program(fn, reset_and_keys, repeats: int) -> list[float]:
    import jax

    reset, keys = reset_and_keys
    ts = jax.block_until_ready(reset(keys))
    times = []
    for r in range(repeats):
        t0 = time.perf_counter()
        ts, total = fn(ts, jax.random.PRNGKey(2 + r))
        jax.block_until_ready(total)
        times.append(time.perf_counter() - t0)
    return times


def row(name, model, batch, steps, solver, rk4, compile_s, times) -> dict:
    run_s = statistics.median(times)
    return {
        "env": name,
        "model": model,
        "solver": solver,
        "rk4": rk4,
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
    p.add_argument("--batches", default="1,32,1024,32768")
    p.add_argument("--steps", type=int, default=100, help="batched steps per timed scan")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--compile-workers", type=int, default=4, help="programs compiled at once")
    p.add_argument(
        "--solvers",
        default="default",
        help="constraint-solver settings to compare: 'default' (the model file's) or ITERxLS",
    )
    p.add_argument(
        "--rk4",
        default="rolled",
        help="RK4 bodies' step to compare: 'rolled' (rlbench's) and/or 'mjx' (mjx.step's)",
    )
    p.add_argument(
        "--group-by",
        choices=["env-model", "env", "all"],
        default="env-model",
        help="which programs compile together before they are timed",
    )
    p.add_argument(
        "--out", default=None, help="JSON path (default benchmarks/results/physics.json)"
    )
    args = p.parse_args(argv)
    if args.small:
        args.batches, args.steps, args.repeats = "1,2", 5, 2
        # the probe task: the script's logic, not MJX (tests/test_envs.py compiles the bodies)
        args.models, args.envs = "gymnasium", "pointmass"
    out = args.out or os.path.join(os.path.dirname(__file__), "results", "physics.json")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    header = environment_record(sys.argv)
    solvers = args.solvers.split(",")
    for spec in solvers:
        parse_solver(spec)  # refuse a bad spec before anything compiles
    steppers = args.rk4.split(",")
    for rk4 in steppers:
        if rk4 not in RK4_STEPS:
            raise SystemExit(f"--rk4: '{rk4}' is not one of {', '.join(RK4_STEPS)}")
    models = args.models.split(",")

    def cases(name, group_models):
        return [
            (name, model, int(batch), args.steps, solver, rk4)
            for model in group_models
            for solver in solvers
            for rk4 in steppers
            for batch in args.batches.split(",")
        ]

    if args.group_by == "all":
        groups = [[c for name in args.envs.split(",") for c in cases(name, models)]]
    elif args.group_by == "env":
        groups = [cases(name, models) for name in args.envs.split(",")]
    else:
        groups = [cases(name, [m]) for name in args.envs.split(",") for m in models]
    rows, compile_wall = [], 0.0
    for cases in groups:  # compile a group in parallel, then time it with nothing else running
        t0 = time.perf_counter()
        with ThreadPoolExecutor(max(1, args.compile_workers)) as pool:
            built = list(pool.map(lambda c: build(*c), cases))
        compile_wall += time.perf_counter() - t0
        header["compile_wall_s"] = compile_wall
        print(f"compiled {len(cases)} programs in {time.perf_counter() - t0:.1f} s", flush=True)
        for case, (fn, reset_and_keys, compile_s) in zip(cases, built, strict=True):
            rows.append(row(*case, compile_s, time_program(fn, reset_and_keys, args.repeats)))
            keys = ("env", "model", "solver", "rk4", "batch", "env_steps_per_s")
            print(json.dumps({k: rows[-1][k] for k in keys}), flush=True)
            with open(out, "w") as f:  # after every row, so a cut-off run keeps what it measured
                json.dump({**header, "results": rows}, f, indent=2)
        del built
    print_table(
        rows,
        [
            "env",
            "model",
            "solver",
            "rk4",
            "batch",
            "compile_s",
            "env_steps_per_s",
            "latency_ms_per_step",
        ],
    )
    return {**header, "results": rows}


if __name__ == "__main__":
    main()
