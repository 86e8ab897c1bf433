"""Seed scaling: N seeds in one vmapped program against one seed, for PPO and SAC presets.

For each preset and seed count: compile time apart, the median wall-clock of ``--iterations``
training iterations (learning iterations for SAC: the warm-up is skipped, so its buffer is the
initial one, which costs the same to sample), cost per seed, the speed-up over running the same
seeds one after another (N x T(1) / T(N)), env steps/s, and the program's device memory from
XLA's memory analysis. Programs are compiled in parallel threads (``--compile-workers``), then
timed one at a time with nothing else running. Evaluation is switched off while timing.

  python benchmarks/seeds.py --small
  python benchmarks/seeds.py --presets ppo_study_x32,ppo_tuned --seeds 1,8,32,64 --out ...
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict
from functools import partial

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.common import (  # noqa: E402
    add_overrides_argument,
    compose,
    environment_record,
    print_table,
    program_bytes,
    timed,
)

NO_EVAL = "algo.eval_every=1000000000"
# label -> hydra overrides. The SAC presets log (and so are timed) over shorter iterations than
# the presets' own, which changes only the scan length, not the per-step work.
PRESETS = {
    "ppo_study": ["experiment=paper_ppo_halfcheetah"],  # strict: one environment per seed
    "ppo_study_x32": [
        "experiment=paper_ppo_halfcheetah",
        "algo.num_envs=32",
        "algo.rollout_steps=64",
    ],
    "ppo_base_study_x32": [
        "experiment=paper_ppo_base_halfcheetah",
        "algo.num_envs=32",
        "algo.rollout_steps=64",
    ],
    "ppo_tuned": ["experiment=tuned_ppo_halfcheetah"],
    "sac_study": [
        "experiment=paper_sac_halfcheetah",
        "algo.log_every=100",
        "algo.warmup_steps=100",
    ],
    # the study grid's SAC: one update per environment step as 64 updates per vectorised step
    # of 64 environments (update-bound where the strict preset is physics-bound)
    "sac_study_x64": [
        "experiment=paper_sac_halfcheetah",
        "algo.num_envs=64",
        "algo.updates_per_step=64",
        "algo.log_every=640",
        "algo.warmup_steps=640",
    ],
    # SAC in Brax's form (128 environments, 16 updates of 512 per step: experiment=brax_sac_*);
    # records made before this name was given call it sac_tuned
    "sac_brax_form": [
        "experiment=brax_sac_halfcheetah",
        "algo.log_every=1280",
        "algo.warmup_steps=1280",
    ],
    # tiny, for --small on a CPU
    "ppo_small": [
        "algo=ppo",
        "env=pointmass",
        "algo.num_envs=4",
        "algo.rollout_steps=32",
        "algo.num_minibatches=4",
        "algo.num_epochs=2",
        "total_steps=4096",
    ],
    "sac_small": [
        "algo=sac",
        "env=pointmass",
        "algo.num_envs=2",
        "algo.batch_size=32",
        "algo.buffer_size=2000",
        "algo.log_every=50",
        "algo.warmup_steps=50",
        "algo.actor_hidden=[16,16]",
        "algo.critic_hidden=[16,16]",
        "total_steps=1000",
    ],
}


def build(label: str, seeds: int, iterations: int, extra: list[str] = ()):
    """-> (compiled chunk, fresh-state maker, env steps per seed, compile s, bytes). `extra`:
    hydra overrides applied after the preset's (``--overrides``). The programs are a run's own
    (``rlbench.training.programs``)."""
    from rlbench.training.programs import Programs

    run_cfg, algo_cfg = compose([*PRESETS[label], *extra, f"seeds={seeds}", NO_EVAL])
    programs = Programs.of(run_cfg, algo_cfg)
    start = programs.algo.first_learning_iteration(algo_cfg)
    compile_s = programs.compile_chunk(iterations, programs.state_like())
    compiled = programs.compiled_chunk(iterations)
    steps = iterations * algo_cfg.steps_per_iteration
    total = algo_cfg.num_iterations
    fresh = lambda: (programs.init(), start, total)  # the arguments of one timed call
    return compiled, fresh, steps, compile_s, program_bytes(compiled)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--small", action="store_true", help="tiny probe-task presets for a CPU check")
    p.add_argument("--presets", default="ppo_study_x32,ppo_tuned,sac_study,sac_brax_form")
    p.add_argument("--seeds", default="1,2,4,8,16,32,64")
    p.add_argument("--iterations", type=int, default=2, help="timed iterations per program")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--compile-workers", type=int, default=4)
    add_overrides_argument(p)
    p.add_argument("--out", default=None, help="JSON path (default benchmarks/results/seeds.json)")
    args = p.parse_args(argv)
    if args.small:
        args.presets, args.seeds, args.iterations, args.repeats = "ppo_small,sac_small", "1,2", 1, 2
    labels = args.presets.split(",")
    for label in labels:
        if label not in PRESETS:
            p.error(f"--presets: {label!r} is not one of {sorted(PRESETS)}")
    seed_counts = [int(s) for s in args.seeds.split(",")]
    out = args.out or os.path.join(os.path.dirname(__file__), "results", "seeds.json")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    header = {
        **environment_record(sys.argv),
        "iterations": args.iterations,
        "overrides": args.overrides,
        "presets": {},
        "envs": {},
    }
    rows = []
    for label in labels:
        header["presets"][label] = PRESETS[label]
        # the environment each preset resolved to (solver limits included: the tuned presets cap
        # them, so a record says what ran even where --overrides is empty)
        header["envs"][label] = asdict(compose([*PRESETS[label], *args.overrides])[0].env)
        with ThreadPoolExecutor(max(1, args.compile_workers)) as pool:
            one_preset = partial(build, label, iterations=args.iterations, extra=args.overrides)
            built = list(pool.map(one_preset, seed_counts))
        one = None
        for n, (fn, make_args, steps, compile_s, nbytes) in zip(seed_counts, built, strict=True):
            times = timed(fn, make_args, args.repeats)
            run_s = statistics.median(times)
            one = run_s if n == 1 else one
            rows.append(
                {
                    "preset": label,
                    "seeds": n,
                    "compile_s": round(compile_s, 2),
                    "run_s": run_s,
                    "run_s_all": times,
                    "s_per_seed": run_s / n,
                    "cost_vs_1_seed": run_s / one if one else None,
                    "speedup_vs_sequential": n * one / run_s if one else None,
                    "env_steps_per_s": n * steps / run_s,
                    "program_bytes": nbytes,
                }
            )
            print(json.dumps({k: rows[-1][k] for k in ("preset", "seeds", "run_s")}), flush=True)
            with open(out, "w") as f:
                json.dump({**header, "results": rows}, f, indent=2)
        del built
    for r in rows:
        r["memory_MiB"] = None if r["program_bytes"] is None else r["program_bytes"] / 2**20
    print_table(
        rows,
        [
            "preset",
            "seeds",
            "compile_s",
            "run_s",
            "s_per_seed",
            "cost_vs_1_seed",
            "speedup_vs_sequential",
            "env_steps_per_s",
            "memory_MiB",
        ],
    )
    return {**header, "results": rows}


if __name__ == "__main__":
    main()
