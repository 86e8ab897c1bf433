"""Seconds a run spends compiling before it trains, per preset and per XLA flag variant: its
initialisation and its training chunk, built exactly as ``python -m rlbench.run`` builds them
(``rlbench.training.programs``), each in a fresh process with the compilation cache off, so
every number is a cold compile on this machine. Rows are added to ``--out`` (default
benchmarks/results/compile_<card>.json), each with the date, commit and command of its call.

  python benchmarks/compile_time.py --small                               # CPU check (CI)
  python benchmarks/compile_time.py --presets paper_sac_halfcheetah \\
      --variants "default:;autotune0:--xla_gpu_autotune_level=0" --out /tmp/out/compile.json
  python benchmarks/compile_time.py --presets paper_sac_hopper --overrides env.rk4=mjx
  python benchmarks/compile_time.py --study paper --runs sac_hopper,ppo_hopper   # a study's runs

``--study NAME`` compiles the runs of ``configs/study/NAME.yaml`` as ``rlbench.study`` configures
them (its seeds, each run's overrides), named ``NAME/run``, instead of presets.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

SMALL = ["algo=sac", "env=pointmass", "seeds=2"]


def parse_variants(text: str) -> list[tuple[str, str]]:
    """``"name:FLAGS;name2:FLAGS"`` -> [(name, XLA flags)], refused in one line when malformed."""
    out = []
    for part in filter(None, text.split(";")):
        name, sep, flags = part.partition(":")
        if not sep or not name:
            raise SystemExit(f"compile_time.py: --variants: {part!r} is not name:flags")
        out.append((name, flags))
    return out


def child(overrides: list[str]) -> dict:
    """One configuration's compiles in this process: the initialisation (traced, compiled and
    run once) and the chunk of ``chunk_iterations`` (traced, lowered and compiled)."""
    import jax

    jax.config.update("jax_enable_compilation_cache", False)
    from benchmarks.common import compose
    from rlbench.training import driver, programs

    run_cfg, algo_cfg = compose(overrides)
    p = programs.Programs.of(run_cfg, algo_cfg)
    t0 = time.perf_counter()
    state = jax.block_until_ready(p.init())
    init_s = time.perf_counter() - t0
    n = run_cfg.chunk_iterations or driver.auto_chunk(algo_cfg.num_iterations)
    chunk_s = p.compile_chunk(n, state)
    return {"init_s": init_s, "chunk_s": chunk_s, "chunk_iterations": n}


def configurations(args) -> list[tuple[str, list[str]]]:
    """-> [(name, overrides)]: the presets, or a study's runs, each with ``--overrides`` added;
    refused in one line, before anything compiles, when a name or an override is not allowed."""
    from benchmarks.common import compose
    from rlbench.config.hydra import CommandLineError
    from rlbench.studies import plan

    extra = [*(SMALL if args.small else []), *args.overrides]
    if args.study:
        try:
            runs = plan.make_plan({"study": args.study}, []).runs
        except (CommandLineError, OSError, ValueError) as e:
            raise SystemExit(f"compile_time.py: --study {args.study}: {e}") from None
        wanted = args.runs.split(",") if args.runs else list(runs)
        unknown = [r for r in wanted if r not in runs]
        if unknown:
            raise SystemExit(
                f"compile_time.py: --runs: {unknown[0]!r} is not a run of study {args.study} "
                f"({', '.join(runs)})"
            )
        found = [(f"{args.study}/{r}", [*runs[r], *extra]) for r in wanted]
    else:
        presets = ["quick"] if args.small else args.presets.split(",")
        found = [(p, [f"experiment={p}", *extra]) for p in presets]
    for name, overrides in found:
        try:
            compose(overrides)
        except CommandLineError as e:
            given = f"--study {args.study} ({name})" if args.study else f"--presets {name}"
            raise SystemExit(f"compile_time.py: {' '.join([given, *extra])}: {e}") from None
    return found


def measure(preset: str, overrides: list[str], name: str, flags: str) -> dict:
    """``child`` of ``overrides`` in a fresh process under XLA_FLAGS=``flags``; -> its row."""
    path = os.pathsep.join(filter(None, [ROOT, os.environ.get("PYTHONPATH")]))
    env = {**os.environ, "XLA_FLAGS": flags, "PYTHONPATH": path}
    cmd = [sys.executable, os.path.abspath(__file__), "--child", json.dumps(overrides)]
    t0 = time.perf_counter()
    out = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"compile_time.py: {preset} ({name}) failed:\n{out.stderr[-2000:]}")
    found = json.loads(out.stdout.strip().splitlines()[-1])
    row = {"preset": preset, "variant": name, "xla_flags": flags, "overrides": overrides, **found}
    row["compile_s"] = found["init_s"] + found["chunk_s"]
    row["process_s"] = time.perf_counter() - t0
    return row


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--presets", default="paper_sac_halfcheetah")
    p.add_argument("--variants", default="default:")
    p.add_argument("--small", action="store_true", help="tiny SAC on the probe task (CPU, CI)")
    p.add_argument("--overrides", nargs="*", default=[], help="config overrides for every preset")
    p.add_argument("--study", default=None, help="compile this study's runs instead of presets")
    p.add_argument("--runs", default=None, help="with --study: comma-separated run labels")
    p.add_argument("--out", default=None)
    p.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child is not None:
        print(json.dumps(child(json.loads(args.child))))
        return None
    from benchmarks.common import environment_record, print_table
    from rlbench.storage.results import write_json

    variants = parse_variants(args.variants)
    found = configurations(args)
    env = environment_record(sys.argv)
    card = env["device"].replace(" ", "_").lower()
    out = args.out or os.path.join(ROOT, "benchmarks", "results", f"compile_{card}.json")
    # rows of earlier calls to the same file are kept (a plan's steps add to one record)
    record = json.load(open(out)) if os.path.exists(out) else {"rows": []}
    record.update(env)
    call = {k: env[k] for k in ("date", "git_revision", "command")}  # each row's own provenance
    for preset, overrides in found:
        for name, flags in variants:
            record["rows"].append({**measure(preset, overrides, name, flags), **call})
            write_json(out, record)  # a stopped call keeps the rows measured so far
    print_table(record["rows"], ["preset", "variant", "init_s", "chunk_s", "compile_s"])
    return record


if __name__ == "__main__":
    main()
