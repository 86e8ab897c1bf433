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

``at_once`` (default 1) steps run side by side as child processes (``rlbench.studies.jobs``, the
study's own scheduler), in plan order as slots free up, each on an equal share of the device's
memory (XLA_PYTHON_CLIENT_MEM_FRACTION, 0.9 / at_once), on a GPU under CUDA MPS (``rlbench.studies.mps``):
small-batch runs leave a GPU mostly idle, so several share it for little loss each (their
wall-clocks are then contended, and the record says so). Each step gets at most its ``budget_s``
and never runs into the last ``reserve_s`` (default 100) of the call: then it gets SIGTERM, so a
run or study finishes its chunk and writes everything, and a later call with the same ``--work``
(on the same warm machine) resumes it. Steps already complete are skipped. Everything the steps
wrote, but checkpoints and TensorBoard files, is packed into ``<out>/drive_<plan>.tgz``, with
``<out>/drive_<plan>.json`` recording each step's command, seconds and exit code, the device,
versions and commit (prefixed names, so that a step's own ``{out}/<plan>.json`` is never
overwritten). ``--detach`` runs the driver in the background, past the end of the GPU call that
started it, and ``--wait S`` in a later call on the same machine follows it. A step longer than
one machine's time: ``--keep-checkpoints`` packs its checkpoint too, and a later call on another
machine unpacks the archive into its ``--work`` (``tar xzf drive_<plan>.tgz -C WORK``) and runs
the same plan, which resumes the step from it.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import tarfile
import time
import tomllib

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


def pack(work: str, archive: str, checkpoints: bool = False) -> None:
    """Everything under ``work`` into ``archive`` but TensorBoard files and locks, and the
    checkpoints only where ``checkpoints`` (a run that a later machine resumes)."""

    def keep(info):
        parts = info.name.split("/")
        dropped = (
            "tb" in parts or parts[-1] == ".lock" or (not checkpoints and "checkpoint" in parts)
        )
        return None if dropped else info

    with tarfile.open(archive, "w:gz") as tar:
        tar.add(work, arcname=".", filter=keep)


def jobs_of(plan: dict, work: str, out: str, deadline: float, reserve: float) -> list:
    """Each step as a job (``rlbench.studies.jobs``): done when ``complete``, SIGTERMed at its budget or
    ``reserve`` seconds before the call's deadline, not started with 30 s or less left."""
    from rlbench.studies.jobs import Job

    made = []
    for step in plan["step"]:
        cmd, resumed = command(step, work, out)
        if step["kind"] == "script":  # done: it exited 0 (its marker file)
            marker = os.path.join(work, step["name"], "done")
            cmd = [
                "bash",
                "-c",
                f"{shlex.join(cmd)} && mkdir -p {shlex.quote(os.path.dirname(marker))} && touch {shlex.quote(marker)}",
            ]
        last = deadline - reserve
        made.append(
            Job(
                step["name"],
                cmd,
                done=lambda step=step: complete(step, work),
                env={k: str(v) for k, v in step.get("env", {}).items()},
                log=os.path.join(work, f"{step['name']}.log"),
                timeout=float(step["budget_s"]) if "budget_s" in step else None,
                deadline=last,
                grace=GRACE_S,
                skip_reason=lambda last=last: (
                    "not started: no time left in this call"
                    if last - time.monotonic() <= 30
                    else None
                ),
            )
        )
        made[-1].resumed = resumed
    return made


STATUS = {"done": "complete", "done earlier": "complete in an earlier call"}


def detach(argv: list[str], work: str) -> None:
    """``--detach``: the same command in a new process session that outlives this one (a GPU
    call's command may run 10 minutes; the machine stays warm between calls), its output in
    ``<work>/drive.log``; ``--wait`` follows it."""
    os.makedirs(work, exist_ok=True)
    rest = [a for a in argv if a != "--detach"]
    with open(os.path.join(work, "drive.log"), "a") as log:
        proc = subprocess.Popen(
            [sys.executable, os.path.abspath(__file__), *rest],
            stdout=log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
        )
    with open(os.path.join(work, "drive.pid"), "w") as f:
        f.write(str(proc.pid))
    print(f"[drive] detached as pid {proc.pid}; output in {os.path.join(work, 'drive.log')}")


def wait(work: str, seconds: float) -> bool:
    """``--wait S``: follow a detached driver for up to S seconds; -> whether it has ended."""
    with open(os.path.join(work, "drive.pid")) as f:
        pid = int(f.read())
    end = time.monotonic() + seconds
    alive = True
    while alive and time.monotonic() < end:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            alive = False
        else:
            time.sleep(2)
    with open(os.path.join(work, "drive.log")) as f:
        print("".join(f.readlines()[-40:]), end="")
    print(f"[drive] {'still running' if alive else 'ended'}")
    return not alive


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("plan", nargs="?")
    p.add_argument("--work", default=None, help="where steps write (default /tmp/drive_<plan>)")
    p.add_argument("--out", default=os.environ.get("OUT", "benchmarks/results"))
    p.add_argument("--only", default=None, help="comma-separated step names to run, in order")
    p.add_argument("--at-once", type=int, default=None, help="steps side by side (plan's at_once)")
    p.add_argument("--detach", action="store_true", help="run in the background (see --wait)")
    p.add_argument("--wait", type=float, default=None, help="follow a detached driver S seconds")
    p.add_argument(
        "--keep-checkpoints",
        action="store_true",
        help="pack the runs' checkpoints too, for a step that another machine resumes",
    )
    args = p.parse_args(argv)
    if args.wait is not None:
        if not args.work:
            raise SystemExit("drive.py: --wait needs --work (the detached driver's)")
        wait(args.work, args.wait)
        return None
    if not args.plan:
        raise SystemExit("drive.py: a plan file is needed")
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
    if args.detach:
        return detach(argv, work)
    out = os.path.abspath(args.out)
    os.makedirs(work, exist_ok=True)
    os.makedirs(out, exist_ok=True)
    deadline = time.monotonic() + float(os.environ.get("DEADLINE", plan.get("budget_s", 580)))
    reserve = float(plan.get("reserve_s", 100))
    for k, v in plan.get("env", {}).items():
        os.environ[k] = str(v)
    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [ROOT, os.environ.get("PYTHONPATH")]))
    at_once = min(plan.get("at_once", 1), len(plan["step"]))
    say = lambda text: print(f"[drive] {text}", flush=True)
    todo = jobs_of(plan, work, out, deadline, reserve)
    outcomes = run_jobs(todo, at_once, say)
    steps = []
    for job, step in zip(todo, plan["step"], strict=True):
        o = outcomes[job.name]
        row = {"name": step["name"], "kind": step["kind"]}
        if o.started is not None:
            row.update(command=job.command, resumed=job.resumed, at_once=at_once)
            row.update(returncode=o.returncode, seconds=o.ended - o.started)
            row["budget_s"] = job.timeout
        row["status"] = STATUS.get(o.status) or o.reason or "stopped or failed"
        steps.append(row)
    from rlbench.storage.provenance import environment_record

    record = {**environment_record(sys.argv), "plan": args.plan, "steps": steps}
    with open(os.path.join(out, f"drive_{name}.json"), "w") as f:
        json.dump(record, f, indent=2)
    pack(work, os.path.join(out, f"drive_{name}.tgz"), args.keep_checkpoints)
    for row in steps:
        print(f"| {row['name']} | {row['status']} | {row.get('seconds', 0):.0f} s |")
    return record


def run_jobs(todo: list, at_once: int, say) -> dict:
    """The steps, ``at_once`` side by side: on a GPU under CUDA MPS (the card's memory split
    between them), elsewhere as plain processes."""
    import contextlib

    from rlbench.studies import jobs, mps

    gpus = mps.gpus()
    share = mps.shared(say) if gpus and at_once > 1 else contextlib.nullcontext(None)
    with share as mps_env:
        slot = mps.slot_env(mps_env, at_once)
        on_end = lambda j, o: say(f"{j.name}: {STATUS.get(o.status) or o.reason or o.status}")
        sched = jobs.Scheduler({"device": [slot] * at_once}, echo=print, on_end=on_end, cwd=ROOT)
        for j in todo:
            if j.done() is False:
                say(f"{j.name}: {j.command}")
        return sched.run(todo)


if __name__ == "__main__":
    main()
