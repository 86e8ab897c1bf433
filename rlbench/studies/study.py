"""The whole study in one command: ``python -m rlbench.study study=paper|tuned|quick [seeds=N]
[out_dir=DIR] [per_device=K] [critical=none|priority|threads:N] [algo.*=... env.*=...]``
(``rlbench-study`` once installed).

A study is a set of runs (``configs/study/<name>.yaml``: a label and the ``rlbench.run``
overrides of each). It writes ``<out_dir>/<date>/<time>_<study>/``: one run directory per
configuration (the layout ``rlbench.run`` writes), each run's Gymnasium check and video mosaic,
then one ``report.md`` with its figures that answers the study. Every run is composed and checked
before anything is created.

The study is a scheduler of child processes (``rlbench.studies.jobs``; the jobs:
``rlbench.studies.steps``): each run is ``python -m rlbench.run``, its Gymnasium check
``python -m rlbench.evaluate RUN --gymnasium``, its video ``python -m rlbench.video RUN``. Runs train side by side, ``per_device`` at a time on each device
(on a GPU under CUDA MPS, which the study starts and stops itself); checks and videos run on the
host's cores while the device trains the next runs; the report is written once every run is in.
Each run's cost is predicted before it starts (``rlbench.studies.costs``, from earlier runs of the
same shapes or the structural model): the longest starts first, and ``critical=priority`` (or
``threads:N``) lets the others yield the card to it under MPS. ``study.json`` records when each run was queued, compiled, trained, checked and filmed, and the
report draws it. Ctrl-C or SIGTERM stops every job within seconds, keeping what is written;
``resume=STUDY_DIR`` keeps finished runs, checks and videos, continues unfinished runs from their
checkpoints, and recomputes nothing.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time

from rlbench.config import hydra as cli
from rlbench.runtime import processes
from rlbench.studies import costs
from rlbench.studies.plan import Plan, check, make_plan, parse
from rlbench.studies.steps import STOP_GRACE_S, STUDY_FILE, make_jobs, pools


def describe_end(job, outcome, runs: int, counts: dict) -> str | None:
    """The study's line as a job ends (None for a job done in an earlier session)."""
    kind = job.name.split("/")[1]
    if outcome.status == "done earlier":
        return None
    took = ""
    if outcome.started is not None and outcome.ended is not None:
        took = f" in {(outcome.ended - outcome.started) / 60:.1f} min"
    if outcome.status == "done":
        if kind == "train":
            counts["trained"] = counts.get("trained", 0) + 1
            return f"{job.label}: trained{took} ({counts['trained']}/{runs} runs)"
        return None if kind == "probe" else f"{job.label}: done{took}"
    if outcome.status == "skipped":
        return (
            None
            if kind == "video" and "render" in outcome.reason
            else (f"{job.label}: skipped ({outcome.reason})")
        )
    if outcome.status == "stopped":
        return None
    where = f"; its output is in {job.log}" if job.log else ""
    if outcome.status == "timed out":
        return f"{job.label}: timed out after {job.timeout:.0f} s and was killed{where}"
    return f"{job.label}: failed (exit {outcome.returncode}){where}"


def timeline(jobs: list, outcomes: dict) -> dict:
    """Per run: when it was queued, started, ended compiling and training, and when its check
    and video ran (seconds since the study's session began; absent where a phase did not run)."""
    rows: dict = {}
    for j in jobs:
        label, kind = j.name.split("/")
        o = outcomes[j.name]
        if label == "render" or o.started is None:
            continue
        row = rows.setdefault(label, {"queued": o.queued})
        row[kind] = [o.started, o.ended]
        if "compiled" in o.marks:
            row["compiled"] = o.marks["compiled"]
    return rows


def execute(plan: Plan, built: dict, study_dir: str, command: str, resumed: bool) -> dict:
    """Run every job of the study, then write its report."""
    from rlbench.storage import provenance, results
    from rlbench.studies import jobs as jobs_lib
    from rlbench.studies import mps

    say = lambda t: print(f"[study] {t}", file=sys.stderr, flush=True)
    echo = lambda t: print(t, file=sys.stderr, flush=True)
    gpus = mps.gpus()
    device = gpus[0]["name"] if gpus else "cpu"
    table = costs.load()
    predicted = {k: costs.predict(*built[k], device, table) for k in plan.runs}
    todo = make_jobs(plan, built, study_dir, predicted)
    t0 = time.perf_counter()
    counts: dict = {}
    with _mps_if(gpus, plan, say) as mps_env:
        slots, where = pools(plan, mps_env, gpus)
        say(f"study={plan.study}: {len(plan.runs)} runs x {plan.seeds} seeds, {where}; {study_dir}")
        on_end = lambda j, o: (line := describe_end(j, o, len(plan.runs), counts)) and say(line)
        sched = jobs_lib.Scheduler(slots, echo=echo, on_end=on_end)
        restore = processes.stop_on_signals(
            sched, STOP_GRACE_S, say, f"resume={study_dir} continues it"
        )
        try:
            outcomes = sched.run(todo)
        finally:
            restore()
    seconds = time.perf_counter() - t0
    trained = all(
        outcomes[j.name].status in ("done", "done earlier") for j in todo if "/train" in j.name
    )
    rows = timeline(todo, outcomes)
    for label, row in rows.items():
        row["predicted"] = predicted[label].to_json()
    learn_costs(plan, built, study_dir, device, table)
    record = results.read_json(os.path.join(study_dir, STUDY_FILE))
    record.setdefault("sessions", []).append(
        {
            "command": command,
            "resumed": resumed,
            "date": provenance.now(),
            "seconds": seconds,
            "device": device,
            "where": where,
            "complete": trained,
            "timeline": rows,
            "jobs": {j.name: {"command": j.command, **outcomes[j.name].to_json()} for j in todo},
        }
    )
    results.write_json(os.path.join(study_dir, STUDY_FILE), record)
    failed = [j for j in todo if outcomes[j.name].status in ("failed", "timed out")]
    if not trained:
        if sched.stopping is None and failed:
            say(f"{len(failed)} job(s) failed; resume={study_dir} retries them")
            return {**record, "failed": True}
        say(f"stopped; resume={study_dir} continues it (finished runs are kept)")
        return record
    say("writing the report")
    report = jobs_lib.Job(
        "report/report",
        [sys.executable, "-m", "rlbench.report"]
        + [os.path.join(study_dir, k) for k in plan.runs]
        + ["--out", study_dir, "--study", os.path.join(study_dir, STUDY_FILE)],
        label="report",
        pool="host",
        env={"JAX_PLATFORMS": "cpu"},
        log=os.path.join(study_dir, "logs", "report.log"),
        done=lambda: False,
    )
    sched = jobs_lib.Scheduler({"host": [{}]}, echo=echo)
    restore = processes.stop_on_signals(sched, STOP_GRACE_S, say, f"resume={study_dir} writes it")
    try:
        code = sched.run([report])["report/report"].returncode
    finally:
        restore()
    if code != 0 or not os.path.exists(os.path.join(study_dir, "report.md")):
        say(f"the report was not written; resume={study_dir} writes it")
        return {**record, "failed": code != 0 and sched.stopping is None}
    record["wall_seconds"] = time.perf_counter() - t0
    record["sessions"][-1]["report_seconds"] = record["wall_seconds"] - seconds
    results.write_json(os.path.join(study_dir, STUDY_FILE), record)
    say(f"done in {record['wall_seconds'] / 60:.1f} min: {os.path.join(study_dir, 'report.md')}")
    return {**record, "failed": bool(failed)}


def learn_costs(plan: Plan, built: dict, study_dir: str, device: str, table: dict) -> None:
    """Every run that finished into the cost table (``costs``): where later studies find it,
    and beside this one (costs.json)."""
    from rlbench.storage import layout, results

    for label in plan.runs:
        path = os.path.join(study_dir, label, layout.SUMMARY)
        if os.path.exists(path):
            costs.record(table, *built[label], device, results.read_json(path))
    costs.save(table)
    costs.save(table, os.path.join(study_dir, layout.COSTS))


def _mps_if(gpus: list[dict], plan: Plan, say):
    """CUDA MPS for the study where it trains several runs at once on a GPU; else nothing."""
    from rlbench.studies import mps

    if not gpus or plan.per_device == 1 or len(plan.runs) == 1:
        return contextlib.nullcontext(None)
    return mps.shared(say)


def start(argv: list[str]) -> dict:
    from datetime import datetime

    from rlbench.storage import results, rundir

    own, extra = parse(argv)
    command = " ".join(["python -m rlbench.study", *argv])
    if own.get("resume"):
        study_dir = os.path.normpath(own["resume"])
        if extra or set(own) - {"resume"}:
            raise cli.CommandLineError("resume= continues a study as planned; give nothing else")
        record = results.read_json(os.path.join(study_dir, STUDY_FILE))
        plan = Plan(**record["plan"])
        built = check(plan)
        claim = rundir.claim_existing(study_dir, marker=STUDY_FILE)
    else:
        plan = make_plan(own, extra)
        built = check(plan)
        stamp = datetime.now().strftime("%Y-%m-%d/%H-%M-%S")
        study_dir = os.path.join(own.get("out_dir", "studies"), f"{stamp}_{plan.study}")
        claim = rundir.claim_new(study_dir, default_name=True)
        study_dir = claim.path
        results.write_json(
            os.path.join(study_dir, STUDY_FILE), {"plan": plan.to_json(), "command": command}
        )
    try:
        return execute(plan, built, study_dir, command, bool(own.get("resume")))
    finally:
        claim.release()
