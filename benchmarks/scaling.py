"""Device scaling of the sharded seed axis: 1, 2, 4, 8 devices (as many as are visible), at a fixed
number of seeds per device (weak scaling) and at a fixed total (strong scaling).

Each point compiles the preset's training chunk with the seeds split over that many devices
(``rlbench.core.parallel.SeedSharding``), then times ``--iterations`` iterations (median of repeats).
Reported: wall-clock, env steps/s, and efficiency against one device (weak: T(1)/T(n); strong:
T(1)/(n T(n))).

  python benchmarks/scaling.py --small      # forces 2 CPU devices; checks the logic
  python benchmarks/scaling.py --preset ppo_tuned --per-device 4 --total 8 --out ...
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

if "--small" in sys.argv and "xla_force_host_platform_device_count" not in os.environ.get(
    "XLA_FLAGS", ""
):  # must be set before JAX starts
    os.environ["XLA_FLAGS"] = (
        os.environ.get("XLA_FLAGS", "") + " --xla_force_host_platform_device_count=2"
    ).strip()

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.common import compose, environment_record, print_table  # noqa: E402
from benchmarks.seeds import NO_EVAL, PRESETS  # noqa: E402


def measure(label: str, devices: int, seeds: int, iterations: int, repeats: int) -> dict:
    import jax

    from rlbench.training.programs import Programs

    run_cfg, cfg = compose([*PRESETS[label], f"seeds={seeds}", f"devices={devices}", NO_EVAL])
    programs = Programs.of(run_cfg, cfg)  # a run's own programs, its seeds over ``devices``
    start = programs.algo.first_learning_iteration(cfg)
    compile_s = programs.compile_chunk(iterations, programs.state_like())
    times = []
    for _ in range(repeats):
        state = jax.block_until_ready(programs.init())
        t0 = time.perf_counter()
        programs.run_chunk(state, start, iterations)
        times.append(time.perf_counter() - t0)
    run_s = statistics.median(times)
    return {
        "preset": label,
        "devices": devices,
        "seeds": seeds,
        "compile_s": round(compile_s, 2),
        "run_s": run_s,
        "run_s_all": times,
        "env_steps_per_s": seeds * iterations * cfg.steps_per_iteration / run_s,
    }


def main(argv=None):
    import jax

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--small", action="store_true", help="probe task on 2 forced CPU devices")
    p.add_argument("--preset", default="ppo_tuned", help=f"one of {sorted(PRESETS)}")
    p.add_argument("--devices", default="1,2,4,8", help="device counts (those visible are used)")
    p.add_argument("--per-device", type=int, default=4, help="seeds per device (weak scaling)")
    p.add_argument("--total", type=int, default=8, help="total seeds (strong scaling)")
    p.add_argument("--iterations", type=int, default=2)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--out", default=None, help="JSON (default benchmarks/results/scaling.json)")
    args = p.parse_args(argv)
    if args.small:
        args.preset, args.per_device, args.total, args.iterations = "ppo_small", 1, 2, 1
        args.devices = "1,2"
    if args.preset not in PRESETS:
        p.error(f"--preset: {args.preset!r} is not one of {sorted(PRESETS)}")
    visible = jax.device_count()
    counts = [n for n in (int(x) for x in args.devices.split(",")) if n <= visible]
    out = args.out or os.path.join(os.path.dirname(__file__), "results", "scaling.json")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    header = {**environment_record(sys.argv), "preset": PRESETS[args.preset], "visible": visible}
    rows = []
    for mode, seeds_for in (
        ("weak", lambda n: args.per_device * n),
        ("strong", lambda n: args.total),
    ):
        base = None
        for n in counts:
            if seeds_for(n) % n:
                print(f"skip {mode} n={n}: {seeds_for(n)} seeds do not divide", flush=True)
                continue
            r = {
                "mode": mode,
                **measure(args.preset, n, seeds_for(n), args.iterations, args.repeats),
            }
            base = r["run_s"] if n == counts[0] else base
            # weak: the same work per device should take the same time; strong: n devices should
            # take 1/n of the time (both relative to the smallest device count measured)
            if mode == "weak":
                r["efficiency"] = base / r["run_s"]
            else:
                r["efficiency"] = base * counts[0] / (n * r["run_s"])
            rows.append(r)
            print(json.dumps({k: r[k] for k in ("mode", "devices", "seeds", "run_s")}), flush=True)
            with open(out, "w") as f:
                json.dump({**header, "results": rows}, f, indent=2)
    print_table(
        rows, ["mode", "devices", "seeds", "compile_s", "run_s", "env_steps_per_s", "efficiency"]
    )
    return {**header, "results": rows}


if __name__ == "__main__":
    main()
