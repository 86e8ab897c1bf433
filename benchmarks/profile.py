"""Where a training step's time goes, phase by phase, measured by isolation and ablation.

Each phase is the algorithm's own function (``rlbench.algos.*``, not a re-implementation) at a
preset's shapes, vmapped over ``--seeds`` seeds and repeated ``--reps`` times inside one jitted
scan, so dispatch is amortised and the per-call cost is time / reps. A running sum of every
phase's outputs is carried, so XLA cannot drop the work. The whole step is timed the same way, and
the sum of the parts is printed beside it as a consistency check.

SAC: environment step, acting (policy sample), buffer insert, buffer sample, critic update, actor
update, temperature update, target update; and two ablations: the critic update with one Q network
instead of two, and the actor update without the entropy term (a deterministic tanh(mean) action,
loss -min Q). These answer the study's four reasons for SAC's cost: the replay buffer, the twin
critics, the temperature tuning and the entropy objective's gradients, each as a share of the
whole per-environment-step cost.

PPO: rollout (and, inside it, the environment steps alone), advantage computation, update epochs,
and the whole iteration.

  python benchmarks/profile.py --small
  python benchmarks/profile.py --presets sac_study,sac_brax_form,ppo_study_x32,ppo_tuned --out ...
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

from benchmarks.common import (  # noqa: E402
    add_overrides_argument,
    compose,
    environment_record,
    print_table,
)
from benchmarks.phases import phase_table  # noqa: E402
from benchmarks.seeds import PRESETS  # noqa: E402


def build_programs(label: str, seeds: int, reps: dict, extra: list[str] = ()):
    """(phase table, config, [(phase, calls per step, reps, jitted, input)]) for one preset;
    ``extra``: hydra overrides applied after the preset's (``--overrides``)."""
    import jax
    import jax.numpy as jnp

    from rlbench import envs
    from rlbench.algos import module_for
    from rlbench.core.parallel import over_seeds, seed_keys

    run_cfg, cfg = compose([*PRESETS[label], *extra, f"seeds={seeds}"])
    table = phase_table(run_cfg.algo)
    env = envs.from_config(run_cfg.env)
    mod = module_for(run_cfg.algo)
    keys = seed_keys(0, seeds)
    state0 = jax.jit(over_seeds(lambda k: mod.init(cfg, env, k)))(keys)
    phases = table.phases(cfg, env)
    inputs = {name: state0 for name in phases} | table.inputs(cfg, env, state0, keys)
    programs = []
    for name, (fn, calls) in phases.items():
        n = reps["whole"] if name == "WHOLE STEP" else reps.get(name, reps["default"])

        def looped(carry, fn=fn, n=n):
            def body(c, _):
                return fn(*c), None

            (out, acc), _ = jax.lax.scan(body, (carry, jnp.float32(0.0)), None, length=n)
            return out, acc

        prog = jax.jit(over_seeds(looped))
        programs.append((name, calls, n, prog, inputs[name]))
    return table, cfg, programs


def measure(label, seeds, reps, repeats, workers, extra=()) -> list[dict]:
    import jax

    table, cfg, programs = build_programs(label, seeds, reps, extra)
    t0 = time.perf_counter()

    def compile_one(p):
        name, calls, n, prog, x = p
        t = time.perf_counter()
        c = prog.lower(x).compile()
        return c, time.perf_counter() - t

    with ThreadPoolExecutor(max(1, workers)) as pool:
        compiled = list(pool.map(compile_one, programs))
    print(f"[{label}] compiled {len(programs)} programs in {time.perf_counter() - t0:.0f} s")
    rows = []
    for (name, calls, n, _, x), (c, compile_s) in zip(programs, compiled, strict=True):
        times = []
        for _ in range(repeats):
            t = time.perf_counter()
            jax.block_until_ready(c(x))
            times.append(time.perf_counter() - t)
        per_call = statistics.median(times) / n
        rows.append(
            {
                "preset": label,
                "phase": name,
                "calls_per_step": calls,
                "reps": n,
                "compile_s": round(compile_s, 2),
                "ms_per_call": 1000 * per_call,
                "ms_per_step": 1000 * per_call * calls,
                "times_s": times,
            }
        )
    whole = next(r for r in rows if r["phase"] == "WHOLE STEP")["ms_per_step"]
    parts = sum(r["ms_per_step"] for r in rows if r["phase"] in table.parts)
    for r in rows:
        r["share_of_step"] = r["ms_per_step"] / whole
    rows.append(
        {
            "preset": label,
            "phase": "sum of the parts",
            "ms_per_step": parts,
            "share_of_step": parts / whole,
        }
    )
    get = {r["phase"]: r["ms_per_step"] for r in rows}
    rows.append(  # issue 9's target: training reaches >= half the raw physics rate at this batch
        {
            "preset": label,
            "phase": "training / physics ceiling (same batch)",
            "ms_per_step": None,
            "share_of_step": get[table.ceiling] / whole,
        }
    )
    if table.answers is not None:
        answers = table.answers(get)
        for k, v in answers.items():
            rows.append(
                {
                    "preset": label,
                    "phase": f"study's reason: {k}",
                    "ms_per_step": v,
                    "share_of_step": v / whole,
                }
            )
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--small", action="store_true", help="probe-task presets for a CPU check")
    p.add_argument("--presets", default="sac_study,sac_brax_form,ppo_study_x32,ppo_tuned")
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--reps", type=int, default=50, help="repetitions of a phase in one program")
    p.add_argument("--whole-reps", type=int, default=10, help="repetitions of the whole step")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--compile-workers", type=int, default=4)
    add_overrides_argument(p)
    p.add_argument(
        "--out", default=None, help="JSON path (default benchmarks/results/profile.json)"
    )
    args = p.parse_args(argv)
    if args.small:
        args.presets, args.seeds, args.reps, args.whole_reps = "sac_small,ppo_small", 2, 3, 2
        args.repeats = 2
    labels = args.presets.split(",")
    for label in labels:
        if label not in PRESETS:
            p.error(f"--presets: {label!r} is not one of {sorted(PRESETS)}")
    out = args.out or os.path.join(os.path.dirname(__file__), "results", "profile.json")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    header = {
        **environment_record(sys.argv),
        "seeds": args.seeds,
        "overrides": args.overrides,
        "presets": {},
    }
    reps = {
        "default": args.reps,
        "whole": args.whole_reps,
        "rollout": args.whole_reps,
        "env steps alone (inside rollout)": args.whole_reps,
        "update epochs": args.whole_reps,
    }
    rows = []
    for label in labels:
        header["presets"][label] = PRESETS[label]
        rows += measure(label, args.seeds, reps, args.repeats, args.compile_workers, args.overrides)
        with open(out, "w") as f:
            json.dump({**header, "results": rows}, f, indent=2)
    print_table(rows, ["preset", "phase", "ms_per_step", "share_of_step", "compile_s"])
    return {**header, "results": rows}


if __name__ == "__main__":
    main()
