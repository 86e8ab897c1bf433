"""SAC's update loop against its latency floor: microseconds and kernels per gradient update of
the study SAC (64 environments x 64 updates of batch 256 per vectorised step), a whole training
run, and Brax's ``sac.train`` at matched settings beside it, in one process on one card.

  python benchmarks/sac_speed.py --small                  # CPU check of every part (CI)
  python benchmarks/sac_speed.py --parts updates --variants base:,block:algo.block_sampling=true
  python benchmarks/sac_speed.py --parts train,brax --train-steps 1000000 --brax-steps 204800

Parts (each appends its rows to ``--out``, default benchmarks/results/sac_speed_<card>.json):
- ``updates``: for each variant (a name and extra overrides), one compiled program of
  ``--blocks`` vectorised steps' updates alone (no environment step) on a full buffer, over
  ``--seeds`` seeds; the median seconds per call over ``--repeats`` calls -> microseconds per
  update; with ``--trace``, a ``jax.profiler`` trace of one call, parsed into device kernels (and
  memory copies) per update, microseconds per kernel, and each XLA op's launches and
  microseconds per update (``kernels_by_op``: which ops the update's chain is made of).
- ``train``: the tuned SAC preset (``--preset``) for ``--train-steps`` steps over ``--seeds``
  seeds through rlbench's own driver: training and compile seconds, final returns.
- ``brax``: rlbench and Brax's ``sac.train`` each for ``--brax-steps`` steps, one seed, same
  environment, batch, updates per step, learning rate, buffer and warm-up: both wall-clocks
  (compile included) and ``ratio`` = rlbench / Brax.
XLA flags (command buffers) hold for a whole process: run the script once per flag set, with a
``--label``, and the rows land in one file.
"""

from __future__ import annotations

import argparse
import glob
import gzip
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.common import compose, environment_record, print_table  # noqa: E402

PRESET = "tuned_sac_hopper"
SMALL = [
    "algo.num_envs=4",
    "algo.updates_per_step=4",
    "algo.batch_size=16",
    "algo.buffer_size=2000",
    "algo.warmup_steps=400",
    "algo.log_every=400",
    "algo.actor_hidden=[16,16]",
    "algo.critic_hidden=[16,16]",
    "algo.eval_every=1000000",
    "env=pointmass",
]


def parse_variants(text: str) -> list[tuple[str, list[str]]]:
    """ "name:a=1,b=2;name2:" -> [(name, [a=1, b=2]), (name2, [])]."""
    out = []
    for item in filter(None, text.split(";")):
        name, _, overrides = item.partition(":")
        out.append((name, [o for o in overrides.split(",") if o]))
    return out


def warm_state(cfg, env, seeds: int):
    """Seeds' SAC states with a full replay buffer of random transitions (what the update loop
    sees after warm-up; its contents do not change its cost)."""
    import jax

    from rlbench.algos import sac
    from rlbench.core.parallel import over_seeds, seed_keys

    state = jax.jit(over_seeds(lambda k: sac.init(cfg, env, k)))(seed_keys(0, seeds))
    buf = state.buffer
    storage = jax.random.normal(jax.random.PRNGKey(1), buf.storage.shape, buf.storage.dtype)
    full = buf.replace(storage=storage, size=buf.size * 0 + buf.rows)
    return state.replace(buffer=full)


def updates_program(cfg, env, blocks: int):
    """(state) -> state: ``blocks`` vectorised steps' gradient updates over seeds, no env step."""
    import jax

    from rlbench.algos import sac
    from rlbench.algos.sac import learner as sac_learner
    from rlbench.core.parallel import over_seeds

    sp = sac_learner.spec(cfg, env.action_size)

    def one_seed(state):
        def block(state, _):
            (learner, key), m = sac.updates(sp, state)
            return state.replace(learner=learner, key=key), m["critic_loss"].mean()

        return jax.lax.scan(block, state, None, length=blocks)

    return jax.jit(over_seeds(one_seed), donate_argnums=0)


def count_kernels(trace_dir: str) -> dict:
    """Device kernels and memory copies in a jax.profiler trace (perfetto JSON): GPU stream
    events, and ``by_op``: per XLA op (the event's ``hlo_op``, else its kernel name) and kernel
    name, launches and summed microseconds, longest first. Keyed by both: an op that launches
    several kernels (a command buffer, XLA's CUDA graph of a loop body, holds every kernel of
    the update) lists each of them. None where the trace holds no device streams (a CPU)."""
    none = {"kernels": None, "copies": None, "kernel_us": None, "by_op": None}
    paths = glob.glob(os.path.join(trace_dir, "**", "perfetto_trace.json.gz"), recursive=True)
    if not paths:
        return none
    trace = json.loads(gzip.open(sorted(paths)[-1]).read())
    events = trace if isinstance(trace, list) else trace.get("traceEvents", [])
    procs = {e["pid"]: e["args"]["name"] for e in events if e.get("name") == "process_name"}
    threads = {
        (e["pid"], e["tid"]): e["args"]["name"] for e in events if e.get("name") == "thread_name"
    }
    kernels = copies = 0
    kernel_us = 0.0
    by_op: dict = {}
    for e in events:
        if e.get("ph") != "X" or "GPU" not in procs.get(e["pid"], ""):
            continue
        if "Stream" not in threads.get((e["pid"], e.get("tid")), ""):
            continue
        if "emcpy" in e["name"] or "emset" in e["name"]:
            copies += 1
            continue
        kernels += 1
        us = float(e.get("dur", 0.0))
        kernel_us += us
        op = (e.get("args") or {}).get("hlo_op") or e["name"]
        key = (op, e["name"])
        entry = by_op.setdefault(key, {"op": op, "kernel": e["name"], "launches": 0, "us": 0.0})
        entry["launches"] += 1
        entry["us"] += us
    if kernels == 0:
        return none
    ranked = sorted(by_op.values(), key=lambda x: -x["us"])
    return {"kernels": kernels, "copies": copies, "kernel_us": kernel_us, "by_op": ranked}


def per_update(by_op: list[dict], n_updates: int, top: int = 120) -> list[dict]:
    """``count_kernels``' ``by_op`` over one call of ``n_updates`` updates, as launches and
    microseconds per update, the ``top`` longest ops."""
    return [
        {
            "op": x["op"],
            "kernel": x["kernel"][:120],
            "launches_per_update": x["launches"] / n_updates,
            "us_per_update": x["us"] / n_updates,
        }
        for x in by_op[:top]
    ]


def part_updates(args, variants, out_dir: str):
    """Yields one row per variant as it is measured (a variant XLA refuses yields its error, and
    the next variant still runs)."""
    import jax
    import numpy as np

    from rlbench import envs

    for name, extra in variants:
        run_cfg, cfg = compose([*args.base, *extra, f"seeds={args.seeds}"])
        env = envs.from_config(run_cfg.env)
        program = updates_program(cfg, env, args.blocks)
        t0 = time.perf_counter()
        try:
            compiled = program.lower(warm_state(cfg, env, args.seeds)).compile()
        except Exception as e:  # noqa: BLE001 - an algorithm this card or XLA cannot run
            error = f"{type(e).__name__}: {str(e).splitlines()[0][:300]}"
            print(f"{name}: not compiled: {error}", file=sys.stderr, flush=True)
            yield {
                "part": "updates",
                "label": args.label,
                "variant": name,
                "overrides": extra,
                "seeds": args.seeds,
                "error": error,
            }
            continue
        compile_s = time.perf_counter() - t0
        times = []
        state = warm_state(cfg, env, args.seeds)
        for _ in range(args.repeats + 1):
            t = time.perf_counter()
            state, _ = jax.block_until_ready(compiled(state))
            times.append(time.perf_counter() - t)
        n_updates = args.blocks * cfg.updates_per_step
        row = {
            "part": "updates",
            "label": args.label,
            "variant": name,
            "overrides": extra,
            "seeds": args.seeds,
            "updates_per_call": n_updates,
            "compile_s": compile_s,
            "call_s_median": float(np.median(times[1:])),
            "us_per_update": 1e6 * float(np.median(times[1:])) / n_updates,
        }
        if args.trace:
            trace_dir = os.path.join(out_dir, f"trace_{args.label}_{name}")
            with jax.profiler.trace(trace_dir, create_perfetto_trace=True):
                state, _ = jax.block_until_ready(compiled(state))
            k = count_kernels(trace_dir)
            row["kernels_per_update"] = k["kernels"] and k["kernels"] / n_updates
            row["copies_per_update"] = k["copies"] and k["copies"] / n_updates
            row["us_per_kernel"] = k["kernels"] and k["kernel_us"] / k["kernels"]
            row["kernels_by_op"] = k["by_op"] and per_update(k["by_op"], n_updates)
        print(f"{name}: {row['us_per_update']:.1f} us/update", file=sys.stderr, flush=True)
        yield row


def part_train(args, overrides: list[str], out_dir: str) -> dict:
    from rlbench.config import hydra as cli
    from rlbench.storage import results
    from rlbench.training.launch import run_one

    run_dir = os.path.join(out_dir, f"train_{args.label}")
    run_cfg, cfg, _ = cli.build(
        [*overrides, f"seeds={args.seeds}", f"total_steps={args.train_steps}"]
    )
    command = "python -m rlbench.run " + " ".join(overrides)
    _, run_dir = run_one(run_cfg, cfg, run_dir, True, command)
    s = results.read_summary(run_dir)
    return {
        "part": "train",
        "label": args.label,
        "overrides": overrides,
        "run_dir": run_dir,
        "seeds": args.seeds,
        "env_steps_per_seed": s["env_steps_per_seed"],
        "rlbench_train_s": s["run_seconds"],
        "compile_s": s["compile_seconds"],
        "final_return_per_seed": s["final_return_per_seed"],
        "final_return_mean": s["final_return_mean"],
        "us_per_update_with_env": 1e6
        * s["run_seconds"]
        / (s["env_steps_per_seed"] / cfg.num_envs * cfg.updates_per_step),
    }


def part_brax(args, overrides: list[str]) -> dict:
    from benchmarks.brax_compare import install_shim, run_brax, run_rlbench
    from rlbench import envs

    shim = install_shim()
    run_cfg, _ = compose(overrides)
    actions = envs.from_config(run_cfg.env).action_size
    # Brax 0.14.2's temperature: Adam at 3e-4 toward an entropy of -0.5 x the action dimension
    brax_temperature = ["algo.alpha_learning_rate=3e-4", f"algo.target_entropy={-0.5 * actions}"]
    matched = [*overrides, *brax_temperature]
    ours, run_cfg, cfg, env = run_rlbench("sac", matched, args.brax_steps, chunks=4)
    brax = run_brax("sac", cfg, env.env, run_cfg.env.episode_length, ours["env_steps"], 4)
    return {
        "part": "brax",
        "label": args.label,
        "overrides": matched,
        "env_steps": ours["env_steps"],
        "brax_env_steps": brax["env_steps"],
        "rlbench_s": ours["total_s"],
        "brax_train_s": brax["total_s"],
        "ratio": ours["total_s"] / brax["total_s"],
        "steady_ratio": ours["steady_s"] / brax["steady_s"]
        if ours["steady_s"] and brax["steady_s"]
        else None,
        "rlbench_return": ours["final_eval_return"],
        "brax_return": brax["final_eval_return"],
        "device_put_replicated_shim": shim,
    }


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--small", action="store_true", help="tiny sizes on the probe task (CPU, CI)")
    p.add_argument("--parts", default="updates,train,brax")
    p.add_argument("--preset", default=PRESET)
    p.add_argument("--variants", default="base:", help="name:override,override;name2:...")
    p.add_argument("--train-variant", default="", help="overrides of the train and brax parts")
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--blocks", type=int, default=20, help="vectorised steps per timed call")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--trace", action="store_true", help="profile one call per variant")
    p.add_argument("--train-steps", type=int, default=1_000_000)
    p.add_argument("--brax-steps", type=int, default=204_800)
    p.add_argument("--label", default="default", help="names this process's rows (XLA flags)")
    p.add_argument("--out", default=None)
    args = p.parse_args(argv)
    from rlbench.runtime import cache
    from rlbench.runtime.noise import quiet

    quiet()
    cache.enable()
    import jax

    args.base = [f"experiment={args.preset}"] + (SMALL if args.small else [])
    if args.small:
        args.seeds, args.blocks, args.repeats = 2, 2, 2
        args.train_steps, args.brax_steps = 1200, 1200
    card = jax.devices()[0].device_kind.replace(" ", "_").lower()
    out = args.out or f"benchmarks/results/sac_speed_{card}.json"
    out_dir = os.path.dirname(os.path.abspath(out))
    record = json.load(open(out)) if os.path.exists(out) else {"rows": []}
    env_record = environment_record(sys.argv)
    record.update(env_record)  # the latest writer's; each row keeps its own process's below
    provenance = {k: env_record[k] for k in ("command", "xla_flags", "git_revision", "date")}
    parts = args.parts.split(",")
    train_overrides = [*args.base, *filter(None, args.train_variant.split(","))]

    def save(row):
        record["rows"].append({**row, **provenance})
        from rlbench.storage.results import write_json

        write_json(out, record)

    if "updates" in parts:
        for row in part_updates(args, parse_variants(args.variants), out_dir):
            save(row)
    if "train" in parts:
        save(part_train(args, train_overrides, out_dir))
    if "brax" in parts:
        save(part_brax(args, train_overrides))
    print_table(
        [r for r in record["rows"] if r["part"] == "updates"],
        [
            "label",
            "variant",
            "us_per_update",
            "kernels_per_update",
            "copies_per_update",
            "compile_s",
        ],
    )
    for r in record["rows"]:
        if r["part"] != "updates":
            print(json.dumps({k: v for k, v in r.items() if k != "final_return_per_seed"}))
    return record


if __name__ == "__main__":
    main()
