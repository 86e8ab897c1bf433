"""The whole command's wall-clock of a study: runs one after another against at once on one
device, each first with an empty compilation cache and then again with the cache the first run
filled (what a user's second start costs).

  python benchmarks/study_timing.py --study quick --per-device 1,2 --out benchmarks/results/study_quick_cpu.json
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def timed_study(args: list[str], cache: str, cwd: str) -> dict:
    env = {**os.environ, "RLBENCH_COMPILATION_CACHE": cache}
    env.pop("JAX_COMPILATION_CACHE_DIR", None)
    cmd = [sys.executable, "-m", "rlbench.study", *args]
    t0 = time.perf_counter()
    out = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    if out.returncode != 0:
        raise SystemExit(f"study_timing.py: {' '.join(cmd)} failed:\n{out.stderr[-2000:]}")
    return {"command": " ".join(["python -m rlbench.study", *args]), "wall_s": seconds}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--study", default="quick")
    p.add_argument("--per-device", default="1,2", help="runs at once per device, each timed")
    p.add_argument("--out", default=None)
    args = p.parse_args(argv)
    from rlbench.storage.provenance import environment_record

    rows = []
    for n in [int(x) for x in args.per_device.split(",")]:
        work = tempfile.mkdtemp(prefix="study_timing_")
        cache = os.path.join(work, "cache")
        try:
            for start in ("empty cache", "warm cache"):
                study_args = [f"study={args.study}", f"per_device={n}", f"out_dir={work}/studies"]
                row = {"per_device": n, "start": start, **timed_study(study_args, cache, work)}
                rows.append(row)
                print(row, flush=True)
        finally:
            shutil.rmtree(work, ignore_errors=True)
    record = {**environment_record(sys.argv), "study": args.study, "results": rows}
    if args.out:
        from rlbench.storage.results import write_json

        write_json(args.out, record)
    return record


if __name__ == "__main__":
    main()
