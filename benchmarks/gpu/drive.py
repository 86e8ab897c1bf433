"""The one GPU driver: runs a plan file's steps within a time budget and gathers what they wrote.

  DEADLINE=580 python benchmarks/gpu/drive.py benchmarks/plans/sac_speed.toml
  python benchmarks/gpu/drive.py benchmarks/plans/small.toml --out /tmp/out   # CPU check (CI)

A plan (TOML) names ``budget_s`` (the whole call; DEADLINE in the environment wins), an optional
``[env]`` table of variables for every step, and ``[[step]]`` tables, run in order:

- ``kind = "run"``: ``python -m rlbench.run`` with ``overrides`` into ``<work>/<name>``;
- ``kind = "study"``: ``python -m rlbench.study`` with ``args``, its study directory
  ``<work>/<name>``;
- ``kind = "script"``: any command line ``cmd`` (a benchmark script), with ``{out}`` replaced by
  the results folder.

``at_once`` (default 1) steps run side by side, in plan order as slots free up, each on an equal
share of the device's memory (XLA_PYTHON_CLIENT_MEM_FRACTION, 0.9 / at_once): small-batch runs
leave a GPU mostly idle, so several share it for little loss each (their wall-clocks are then
contended, and the record says so). Each step gets at most its ``budget_s`` and never runs into
the last ``reserve_s`` (default 100) of the call: at its budget it gets SIGTERM, so a run or study finishes its chunk and writes
everything, and a later call with the same ``--work`` (on the same warm machine) resumes it.
Steps already complete are skipped. Everything the steps wrote, but checkpoints and TensorBoard
files, is packed into ``<out>/<plan>.tgz``, with ``<out>/<plan>.json`` recording each step's
command, seconds and exit code, the device, versions and commit.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import signal
import subprocess
import sys
import tarfile
import threading
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, ROOT)
GRACE_S = 90  # after SIGTERM: the chunk in flight, the checkpoint and the summary
KINDS = ("run", "study", "script")


def check_at_once(value, where: str) -> int:
    """``value`` as the number of steps to run side by side, or a one-line error naming ``where``."""
    if not isinstance(value, int) or isinstance(value, bool) or value < 1:
        raise SystemExit(f"drive.py: {where} must be a whole number >= 1, got {value!r}")
    return value


def read_plan(path: str) -> dict:
    """The plan file, checked: every step has a known kind, a name and what its kind needs."""
    try:
        with open(path, "rb") as f:
            plan = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise SystemExit(f"drive.py: {path}: {e}") from None
    steps = plan.get("step", [])
    if not steps:
        raise SystemExit(f"drive.py: {path}: no [[step]]")
    check_at_once(plan.get("at_once", 1), f"{path}: at_once")
    need = {"run": "overrides", "study": "args", "script": "cmd"}
    for i, s in enumerate(steps):
        kind = s.get("kind")
        if kind not in KINDS or "name" not in s or need[kind] not in s:
            raise SystemExit(
                f"drive.py: {path}: step {i + 1} needs kind (one of {list(KINDS)}), name and "
                f"{need.get(kind, 'what its kind needs')}"
            )
    return plan


def command(step: dict, work: str, out: str) -> tuple[list[str], bool]:
    """The step's command line, and whether it resumes an earlier call's unfinished step."""
    py = sys.executable
    where = os.path.join(work, step["name"])
    if step["kind"] == "run":
        if os.path.exists(os.path.join(where, "config.yaml")):
            return [py, "-m", "rlbench.run", f"resume={where}"], True
        return [py, "-m", "rlbench.run", *step["overrides"], f"hydra.run.dir={where}"], False
    if step["kind"] == "study":
        if os.path.exists(os.path.join(where, "study.json")):
            return [py, "-m", "rlbench.study", f"resume={where}"], True
        return [py, "-m", "rlbench.study", *step["args"], f"out_dir={where}"], False
    return shlex.split(step["cmd"].replace("{out}", out)), False


def complete(step: dict, work: str) -> bool:
    where = os.path.join(work, step["name"])
    if step["kind"] == "run":
        path = os.path.join(where, "summary.json")
    elif step["kind"] == "study":
        path = os.path.join(where, "study.json")
    else:
        path = os.path.join(where, "done")
    if not os.path.exists(path):
        return False
    with open(path) as f:
        record = json.load(f) if path.endswith(".json") else {"complete": True}
    return bool(record.get("complete") or record.get("wall_seconds"))


def run_step(step: dict, cmd: list[str], budget: float, env: dict, log: str) -> dict:
    t0 = time.perf_counter()
    with open(log, "a") as f:
        f.write(f"$ {shlex.join(cmd)}\n")
        f.flush()
        proc = subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT, env=env, cwd=ROOT)
        try:
            code = proc.wait(timeout=budget)
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGTERM)
            try:
                code = proc.wait(timeout=GRACE_S)
            except subprocess.TimeoutExpired:
                proc.kill()
                code = proc.wait()
    return {"returncode": code, "seconds": time.perf_counter() - t0, "budget_s": budget}


def pack(work: str, archive: str) -> None:
    def keep(info):
        parts = info.name.split("/")
        return None if "checkpoint" in parts or "tb" in parts or parts[-1] == ".lock" else info

    with tarfile.open(archive, "w:gz") as tar:
        tar.add(work, arcname=".", filter=keep)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("plan")
    p.add_argument("--work", default=None, help="where steps write (default /tmp/drive_<plan>)")
    p.add_argument("--out", default=os.environ.get("OUT", "benchmarks/results"))
    p.add_argument("--only", default=None, help="comma-separated step names to run, in order")
    p.add_argument("--at-once", type=int, default=None, help="steps side by side (plan's at_once)")
    args = p.parse_args(argv)
    plan = read_plan(args.plan)
    if args.at_once is not None:
        plan["at_once"] = check_at_once(args.at_once, "--at-once")
    if args.only:
        names = {s["name"]: s for s in plan["step"]}
        missing = [n for n in args.only.split(",") if n not in names]
        if missing:
            raise SystemExit(f"drive.py: --only: no step {missing[0]!r} in {args.plan}")
        plan["step"] = [names[n] for n in args.only.split(",")]
    name = os.path.splitext(os.path.basename(args.plan))[0]
    work = os.path.abspath(args.work or f"/tmp/drive_{name}")
    out = os.path.abspath(args.out)
    os.makedirs(work, exist_ok=True)
    os.makedirs(out, exist_ok=True)
    deadline = time.perf_counter() + float(os.environ.get("DEADLINE", plan.get("budget_s", 580)))
    reserve = float(plan.get("reserve_s", 100))
    env = {**os.environ, **{k: str(v) for k, v in plan.get("env", {}).items()}}
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [ROOT, env.get("PYTHONPATH")]))
    log = os.path.join(work, "drive.log")
    at_once = min(plan.get("at_once", 1), len(plan["step"]))
    if at_once > 1:
        env.setdefault("XLA_PYTHON_CLIENT_MEM_FRACTION", f"{0.9 / at_once:.3f}")
    printing = threading.Lock()

    def say(text: str) -> None:
        with printing:
            print(f"[drive] {text}", flush=True)

    def one(step: dict) -> dict:
        row = {"name": step["name"], "kind": step["kind"]}
        left = deadline - time.perf_counter() - reserve
        if complete(step, work):
            row["status"] = "complete in an earlier call"
        elif left <= 30:
            row["status"] = "not started: no time left in this call"
        else:
            cmd, resumed = command(step, work, out)
            budget = min(float(step.get("budget_s", left)), left)
            say(f"{step['name']}: {shlex.join(cmd)} (budget {budget:.0f} s)")
            step_env = {**env, **{k: str(v) for k, v in step.get("env", {}).items()}}
            row.update(command=shlex.join(cmd), resumed=resumed, at_once=at_once)
            step_log = log if at_once == 1 else os.path.join(work, f"{step['name']}.log")
            row.update(run_step(step, cmd, budget, step_env, step_log))
            if step["kind"] == "script" and row["returncode"] == 0:
                os.makedirs(os.path.join(work, step["name"]), exist_ok=True)
                open(os.path.join(work, step["name"], "done"), "w").close()
            row["status"] = "complete" if complete(step, work) else "stopped or failed"
        say(f"{step['name']}: {row['status']}")
        return row

    with ThreadPoolExecutor(at_once) as pool:
        steps = list(pool.map(one, plan["step"]))
    from rlbench.provenance import environment_record

    record = {**environment_record(sys.argv), "plan": args.plan, "steps": steps}
    with open(os.path.join(out, f"{name}.json"), "w") as f:
        json.dump(record, f, indent=2)
    pack(work, os.path.join(out, f"{name}.tgz"))
    for row in steps:
        print(f"| {row['name']} | {row['status']} | {row.get('seconds', 0):.0f} s |")
    return record


if __name__ == "__main__":
    main()
