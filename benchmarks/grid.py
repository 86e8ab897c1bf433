"""Run a list of rlbench configurations one after another and collect their summaries.

Each run is ``python -m rlbench.run <overrides>`` in its own process with a wall-clock budget: at
the budget it gets SIGTERM, finishes its chunk, writes everything and says ``complete: false``.
The collected JSON holds every summary with the exact command and the device.

  python benchmarks/grid.py --small                       # CPU check (two probe-task runs)
  python benchmarks/grid.py --runs benchmarks/runs_ppo.txt --out benchmarks/results/ppo_h100.json

A runs file has one run a line: ``<label> <budget seconds> <hydra overrides...>``. Run again
with the same ``--work``, it keeps the runs that completed and resumes those a budget stopped.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import shlex
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.common import environment_record, print_table  # noqa: E402
from rlbench import checkpoint  # noqa: E402
from rlbench.results import atomic_write, read_summary  # noqa: E402

# SAC on the probe task at CPU size: 1,000 warm-up steps and 64-wide networks (the study's 256-wide
# ones cost a CPU a minute per run here), which still learns the probe task in 4,000 steps
SMALL_SAC = ["total_steps=4000", "algo.warmup_steps=1000"]
SMALL_SAC += ["algo.actor_hidden=[64,64]", "algo.critic_hidden=[64,64]"]

SMALL_RUNS = [  # the probe task, so that CI checks the driver in seconds
    ("probe_ppo", 300, ["algo=ppo", "env=pointmass", "seeds=2", "total_steps=4096"]),
    ("probe_sac", 300, ["algo=sac", "env=pointmass", "seeds=2", *SMALL_SAC]),
]


def read_runs(path: str):
    """[(label, budget s, overrides)] from a runs file; ValueError naming the file and line for a
    line without a label and a positive whole number of seconds."""
    runs = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            label, *rest = shlex.split(line)
            budget = rest[0] if rest else ""
            if not (budget.isdigit() and int(budget) > 0):
                raise ValueError(
                    f"{path}:{n}: run {label!r}: budget {budget!r} is not a positive whole "
                    "number of seconds (a line is: <label> <budget s> <hydra overrides...>)"
                )
            runs.append((label, int(budget), rest[1:]))
    return runs


def summary_in(run_dir: str) -> dict | None:
    """The summary a run left in ``run_dir`` (None if it left none)."""
    return read_summary(run_dir) if os.path.exists(os.path.join(run_dir, "summary.json")) else None


def resumable(run_dir: str) -> bool:
    """Whether a run is resumed rather than started: it has a complete checkpoint and no summary
    saying it is complete. A run killed before it wrote its summary (its call ran past the
    device's time limit) resumes from its last checkpoint too."""
    before = summary_in(run_dir)
    done = before is not None and before.get("complete")
    return not done and checkpoint.exists(os.path.join(run_dir, "checkpoint"))


def run_command(overrides: list[str]) -> str:
    """The command a runs-file line stands for, as the record names it."""
    return "python -m rlbench.run " + " ".join(overrides)


def start_run(label: str, overrides: list[str], out_dir: str, env: dict | None = None) -> dict:
    """Start ``python -m rlbench.run`` for one run in its own process; returns its handle.

    A run an earlier call stopped (see ``resumable``) is resumed from its checkpoint instead, its
    log appended to: a runs file can span several calls on the same machine."""
    run_dir = os.path.join(out_dir, label)
    resume = resumable(run_dir)
    if resume:
        cmd = [sys.executable, "-m", "rlbench.run", f"resume={run_dir}"]
    else:
        cmd = [sys.executable, "-m", "rlbench.run", *overrides, f"hydra.run.dir={run_dir}"]
    log = open(os.path.join(out_dir, f"{label}.log"), "a" if resume else "w")
    proc = subprocess.Popen(
        cmd, stdout=log, stderr=subprocess.STDOUT, env={**os.environ, **(env or {})}
    )
    return {
        "label": label,
        "overrides": overrides,
        "run_dir": run_dir,
        "proc": proc,
        "log": log,
        "t0": time.perf_counter(),
        "resumed": resume,
    }


def _calls(work: str) -> list[dict]:
    path = os.path.join(work, "calls.json")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return json.load(f)


def _write_calls(work: str, calls: list[dict]) -> None:
    atomic_write(os.path.join(work, "calls.json"), json.dumps(calls, indent=2))


def start_call(work: str, labels: list[str]) -> None:
    """Append this call to ``<work>/calls.json`` before any run starts, its wall-clock unknown
    (null): a call killed from outside (past the device's time limit) stays on record."""
    calls = _calls(work)
    date = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
    calls.append({"date": date, "wall_seconds": None, "ran": labels})
    _write_calls(work, calls)


def end_call(work: str, wall_seconds: float) -> list[dict]:
    """Set this call's wall-clock (start of its first run to the end of its last) and return
    every call's record so far: a grid resumed over several calls on one machine is timed as the
    sum of its calls, compiles repeated on resuming included."""
    calls = _calls(work)
    calls[-1]["wall_seconds"] = wall_seconds
    _write_calls(work, calls)
    return calls


def totals(calls: list[dict]) -> dict:
    """The grid's wall-clock summed over its calls. A call killed from outside has none, so the
    sum is then a lower bound, and the count of such calls says so."""
    return {
        "wall_seconds_all_calls": sum(c["wall_seconds"] or 0.0 for c in calls),
        "calls_without_wall_clock": sum(c["wall_seconds"] is None for c in calls),
    }


def finish_run(handle: dict, budget: float) -> dict:
    """Wait for a started run until ``budget`` seconds after its start, then SIGTERM it (it
    finishes its chunk and writes its results; killed 90 s later if it has not). Its record."""
    proc = handle["proc"]
    try:
        proc.wait(timeout=max(0.0, budget - (time.perf_counter() - handle["t0"])))
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGTERM)  # the run stops after its chunk and writes its results
        try:
            proc.wait(timeout=90)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    handle["log"].close()
    wall = time.perf_counter() - handle["t0"]
    return {
        "label": handle["label"],
        "command": run_command(handle["overrides"]),
        "returncode": proc.returncode,
        "resumed": handle["resumed"],
        "budget_seconds": budget,
        "process_wall_seconds": wall,
        "summary": summary_in(handle["run_dir"]),
    }


def print_result(record: dict) -> None:
    s = record["summary"] or {}
    print(
        f"[grid] {record['label']}: {s.get('final_return_mean')} complete={s.get('complete')}",
        flush=True,
    )


def run_sequentially(runs, out_dir: str) -> list[dict]:
    """Each run in turn, alone on the device."""
    results = []
    for label, budget, overrides in runs:
        print(f"[grid] {label}: {' '.join(overrides)} (budget {budget} s)", flush=True)
        results.append(finish_run(start_run(label, overrides, out_dir), budget))
        print_result(results[-1])
    return results


def run_concurrently(runs, out_dir: str) -> list[dict]:
    """Start every run at once on the same device, each limited to an equal share of its memory
    (XLA_PYTHON_CLIENT_MEM_FRACTION). Their wall-clocks are then contended: each record says how
    many runs shared the device."""
    share = {"XLA_PYTHON_CLIENT_MEM_FRACTION": f"{0.9 / len(runs):.3f}"}
    handles = [(start_run(label, ov, out_dir, share), budget) for label, budget, ov in runs]
    for label, budget, ov in runs:
        print(f"[grid] {label}: {' '.join(ov)} (budget {budget} s, concurrent)", flush=True)
    results = []
    for h, budget in handles:
        results.append({**finish_run(h, budget), "concurrent_runs": len(runs)})
        print_result(results[-1])
    return results


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--small", action="store_true", help="two tiny CPU runs on the probe task")
    p.add_argument("--runs", help="runs file: <label> <budget s> <overrides...> per line")
    p.add_argument("--work", default="runs/grid", help="where the run directories go")
    p.add_argument("--out", default=None, help="JSON path for the collected summaries")
    p.add_argument(
        "--concurrent",
        action="store_true",
        help="start every run at once on one device (each gets an equal memory share); their "
        "wall-clocks are then contended and say so",
    )
    p.add_argument(
        "--max-budget",
        type=int,
        default=None,
        help="cap every run's budget at this many seconds (to fit a deadline)",
    )
    args = p.parse_args(argv)
    if args.max_budget is not None and args.max_budget <= 0:
        p.error(f"--max-budget: {args.max_budget} is not a positive number of seconds")
    if not args.small and not args.runs:
        p.error("--runs: a runs file is needed unless --small is given")
    try:
        runs = SMALL_RUNS if args.small else read_runs(args.runs)
    except (OSError, ValueError) as e:
        p.error(f"--runs: {e}")
    if args.max_budget is not None:
        runs = [(label, min(budget, args.max_budget), ov) for label, budget, ov in runs]
    os.makedirs(args.work, exist_ok=True)
    done = {}  # runs an earlier call on this machine finished: kept, not run again
    for label, _, overrides in runs:
        s = summary_in(os.path.join(args.work, label))
        if s is not None and s.get("complete"):
            print(f"[grid] {label}: complete in an earlier call, kept", flush=True)
            done[label] = {
                "label": label,
                "command": run_command(overrides),
                "returncode": 0,
                "earlier_call": True,
                "summary": s,
            }
    todo = [r for r in runs if r[0] not in done]
    start_call(args.work, [r[0] for r in todo])
    t0 = time.perf_counter()
    ran = (
        (run_concurrently if args.concurrent else run_sequentially)(todo, args.work) if todo else []
    )
    calls = end_call(args.work, time.perf_counter() - t0)
    by_label = {**done, **{r["label"]: r for r in ran}}
    results = [by_label[label] for label, _, _ in runs]
    record = {
        **environment_record(sys.argv),
        "concurrent": args.concurrent,
        "wall_seconds": calls[-1]["wall_seconds"],
        **totals(calls),
        "calls": calls,
        "runs": results,
    }
    out = args.out or os.path.join(args.work, "grid.json")
    with open(out, "w") as f:
        json.dump(record, f, indent=2)
    rows = []
    for r in results:
        s = r["summary"] or {}
        rows.append(
            {
                "run": r["label"],
                "return": f"{s.get('final_return_mean', float('nan')):.0f} ± "
                f"{s.get('final_return_std', float('nan')):.0f}"
                if s
                else "failed",
                "steps/seed": s.get("env_steps_per_seed", 0),
                "complete": s.get("complete"),
                "compile_s": s.get("compile_seconds", float("nan")),
                "run_s": s.get("run_seconds", float("nan")),
                "steps/s": s.get("env_steps_per_second", float("nan")),
            }
        )
    print_table(rows, ["run", "return", "steps/seed", "complete", "compile_s", "run_s", "steps/s"])
    return record


if __name__ == "__main__":
    main()
