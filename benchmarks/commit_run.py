"""Copies a run directory into benchmarks/results/ in its committed form, and says what the results
folder then weighs against its limit (tests/test_results.py holds it there).

  python benchmarks/commit_run.py RUN_DIR benchmarks/results/runs/NAME
  python benchmarks/commit_run.py RUN_DIR DEST --digest-only   # the policy's sha256, not the file

What a committed run keeps: config.yaml, summary.json, run.log, gymnasium_eval.json,
robustness.json, any other small JSON or log the run wrote, its metrics as ``metrics.csv.xz`` (the
same float32 values, in their shortest form) and its videos' stills (``videos/*.png``), never the
checkpoint, TensorBoard files or MP4s. Its ``policy.msgpack`` is kept where a conclusion rests on
replaying it; ``--digest-only`` keeps ``policy.sha256`` instead (a run kept for its curve: a stopped
run, a same-card timing reference, a byte-identical twin), and docs/results.md says so.
"""

from __future__ import annotations

import argparse
import hashlib
import lzma
import os
import shutil
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

# benchmarks/results/ tracked: with the 19 MiB wheelhouse and the GL loaders a GPU call then carries
# about 40 MiB of the 64 MiB it may (benchmarks/gpu/carry.py measures it before a call)
LIMIT_BYTES = 20 * 2**20
SKIP_DIRS = ("checkpoint", "tb")
SKIP_SUFFIXES = (".mp4", ".npz", ".lock")


def metrics_xz(run_dir: str) -> bytes:
    """The run's metrics (any form) as the committed ``metrics.csv.xz``."""
    from rlbench.storage import results

    text = results.metrics_csv(results.read_metrics(run_dir))
    return lzma.compress(text.encode(), preset=9 | lzma.PRESET_EXTREME)


def sha256(path: str) -> str:
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def copy_run(src: str, dest: str, digest_only: bool = False) -> list[str]:
    """``src`` into ``dest`` in committed form (above); -> the files written, relative to dest."""
    from rlbench.storage import results

    if not os.path.exists(os.path.join(src, "summary.json")):
        raise SystemExit(f"commit_run.py: {src}: no summary.json (not a finished run directory)")
    if os.path.exists(dest):
        raise SystemExit(f"commit_run.py: {dest} exists; remove it first")
    written = []
    for dirpath, dirnames, filenames in os.walk(src):
        dirnames[:] = [d for d in dirnames if d not in SKIP_DIRS]
        for name in filenames:
            rel = os.path.relpath(os.path.join(dirpath, name), src)
            if name.endswith(SKIP_SUFFIXES) or name.startswith("metrics.csv"):
                continue
            if name == "policy.msgpack" and digest_only:
                out = os.path.join(dest, os.path.dirname(rel), "policy.sha256")
                os.makedirs(os.path.dirname(out), exist_ok=True)
                with open(out, "w") as f:
                    f.write(f"{sha256(os.path.join(dirpath, name))}  policy.msgpack\n")
                written.append(os.path.relpath(out, dest))
                continue
            os.makedirs(os.path.join(dest, os.path.dirname(rel)), exist_ok=True)
            shutil.copyfile(os.path.join(dirpath, name), os.path.join(dest, rel))
            written.append(rel)
    results.atomic_write_bytes(os.path.join(dest, "metrics.csv.xz"), metrics_xz(src))
    return sorted([*written, "metrics.csv.xz"])


def tracked_bytes(folder: str = "benchmarks/results/") -> int:
    """Bytes of the files under ``folder`` (relative to the checkout) that a commit of it would
    hold: tracked ones and those not yet added (``carry.checkout_files``, what a GPU call sends)."""
    from benchmarks.gpu.carry import checkout_files

    return sum(
        os.path.getsize(os.path.join(ROOT, p)) for p in checkout_files() if p.startswith(folder)
    )


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("run_dir")
    p.add_argument("dest")
    p.add_argument("--digest-only", action="store_true", help="policy.sha256, not the policy")
    args = p.parse_args(argv)
    for rel in copy_run(args.run_dir, args.dest, args.digest_only):
        print(os.path.join(args.dest, rel))
    used = tracked_bytes()
    print(f"benchmarks/results/: {used / 2**20:.2f} MiB of {LIMIT_BYTES / 2**20:.0f} MiB")
    if used > LIMIT_BYTES:
        print("over the limit: remove a superseded run (docs/results.md says which replaced which)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
