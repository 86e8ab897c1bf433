"""The whole study in one command: ``python -m rlbench.study study=paper|tuned|quick [seeds=N]
[out_dir=DIR] [per_device=K] [algo.*=... env.*=...]`` (``rlbench-study`` once installed).

A study is a set of runs (``configs/study/<name>.yaml``: a label and the ``rlbench.run``
overrides of each). It writes ``<out_dir>/<date>/<time>_<study>/``: one run directory per
configuration (the layout ``rlbench.run`` writes), each run's Gymnasium check and video mosaic,
then one ``report.md`` with its figures that answers the study. Every run is composed and checked
before anything is created.

The study is a scheduler of child processes (``rlbench.jobs``): each run is ``python -m
rlbench.run``, its Gymnasium check ``python -m rlbench.evaluate RUN --gymnasium``, its video
``python -m rlbench.video RUN``. Runs train side by side, ``per_device`` at a time on each device
(on a GPU under CUDA MPS, which the study starts and stops itself); checks and videos run on the
host's cores while the device trains the next runs; the report is written once every run is in.
``study.json`` records when each run was queued, compiled, trained, checked and filmed, and the
report draws it. Ctrl-C or SIGTERM stops every job within seconds, keeping what is written;
``resume=STUDY_DIR`` keeps finished runs, checks and videos, continues unfinished runs from their
checkpoints, and recomputes nothing.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time

from rlbench import cli
from rlbench.study_plan import Plan, check, make_plan, parse

STUDY_FILE = "study.json"
RENDER_FILE = "render.json"  # what the rendering probe found (rlbench.video --probe)
STOP_GRACE_S = 5.0  # after a stop request, SIGKILL what still runs (its last checkpoint is kept)
PROBE_TIMEOUT_S = 120.0  # a renderer that has not drawn one frame by then never will
VIDEO_TIMEOUT_S = 900.0  # a run's videos, every seed's whole episode
MAX_AT_ONCE = 8  # runs at once on one GPU under MPS where the study does not say


def _complete(path: str) -> bool:
    from rlbench import results

    try:
        return bool(results.read_json(path).get("complete"))
    except (OSError, results.RunFileError):
        return False


def pools(plan: Plan, mps_env: dict | None, gpus: list[dict]) -> tuple[dict, str]:
    """The scheduler's slots: ``device`` (training runs) and ``host`` (checks, videos, report),
    each slot an environment overlay; and a line saying where runs train."""
    host = max(1, (os.cpu_count() or 2) // 4)
    host_pool = [{"JAX_PLATFORMS": "cpu"}] * host
    if not gpus:
        per = plan.per_device or 1
        return {"device": [{}] * per, "host": host_pool}, f"{per} at a time on the CPU"
    if mps_env is None:  # time-sliced processes lose to one at a time (docs/performance.md)
        per = 1
    else:
        per = plan.per_device or min(len(plan.runs), MAX_AT_ONCE)
    from rlbench.mps import slot_env

    slot = slot_env(mps_env, per)
    device = [{**slot, "CUDA_VISIBLE_DEVICES": str(g["index"])} for _ in range(per) for g in gpus]
    how = "under CUDA MPS" if mps_env else "one at a time (no MPS)"
    return {"device": device, "host": host_pool}, (
        f"{per} at a time on each of {len(gpus)} x {gpus[0]['name']} {how}"
    )


def make_jobs(plan: Plan, built: dict, study_dir: str) -> list:
    """A study's jobs: per run, train -> Gymnasium check -> video (after the rendering probe).
    ``built``: each run's configs, from ``study_plan.check``."""
    from rlbench.envs import GYMNASIUM_IDS, SUITE_ENVS
    from rlbench.jobs import Job

    py, logs = sys.executable, os.path.join(study_dir, "logs")
    jobs = []
    if plan.videos:
        with contextlib.suppress(FileNotFoundError):  # asked again on every start: the host
            os.remove(os.path.join(study_dir, RENDER_FILE))  # may not be the last one
        jobs.append(
            Job(
                "render/probe",
                [py, "-m", "rlbench.video", "--probe", os.path.join(study_dir, RENDER_FILE)],
                label="render",
                done=lambda: os.path.exists(os.path.join(study_dir, RENDER_FILE)),
                pool="host",
                env={"JAX_PLATFORMS": "cpu"},
                log=os.path.join(logs, "render.log"),
                timeout=PROBE_TIMEOUT_S,
                grace=2.0,
            )
        )
    for label, overrides in plan.runs.items():
        run_cfg, _ = built[label]
        run_dir = os.path.join(study_dir, label)
        if os.path.exists(os.path.join(run_dir, "config.yaml")):
            argv = [py, "-m", "rlbench.run", f"resume={run_dir}"]
        else:
            argv = [py, "-m", "rlbench.run", *overrides, f"hydra.run.dir={run_dir}"]
        jobs.append(
            Job(
                f"{label}/train",
                argv,
                label=label,
                done=lambda d=run_dir: _complete(os.path.join(d, "summary.json")),
                log=os.path.join(logs, f"{label}.train.log"),
                marks={"compiled": r"(compiled|loaded from the compilation cache) in "},
                grace=STOP_GRACE_S,
            )
        )
        if run_cfg.env.name not in GYMNASIUM_IDS:
            continue
        jobs.append(
            Job(
                f"{label}/check",
                [py, "-m", "rlbench.evaluate", run_dir, "--gymnasium", "--mjx-from-summary"]
                + ["--episodes", str(plan.episodes), "--workers", str(_check_workers(plan))],
                label=f"{label} check",
                done=lambda d=run_dir: all(
                    os.path.exists(os.path.join(d, f)) for f in _CHECK_FILES
                ),
                after=(f"{label}/train",),
                pool="host",
                env={"JAX_PLATFORMS": "cpu"},
                skip_reason=lambda d=run_dir: _diverged(d),
                log=os.path.join(logs, f"{label}.check.log"),
            )
        )
        env_cfg = built[label][0].env
        if plan.robustness and env_cfg.name in SUITE_ENVS and env_cfg.model == "gymnasium":
            jobs.append(
                Job(
                    f"{label}/robustness",
                    [py, "-m", "rlbench.robustness", run_dir, "--episodes", str(plan.episodes)],
                    label=f"{label} robustness",
                    done=lambda d=run_dir: os.path.exists(os.path.join(d, "robustness.json")),
                    after=(f"{label}/train",),
                    # MJX episodes by the thousand: the device's work, in a training slot freed
                    pool="device",
                    skip_reason=lambda d=run_dir: _diverged(d),
                    log=os.path.join(logs, f"{label}.robustness.log"),
                )
            )
        if plan.videos:
            steps = [] if plan.video_steps is None else ["--steps", str(plan.video_steps)]
            jobs.append(
                Job(
                    f"{label}/video",
                    [py, "-m", "rlbench.video", run_dir, "--gymnasium-episodes", *steps],
                    label=f"{label} video",
                    done=lambda d=run_dir: os.path.exists(os.path.join(d, "videos", "mosaic.mp4")),
                    after=("render/probe", f"{label}/check"),
                    pool="host",
                    env={"JAX_PLATFORMS": "cpu"},
                    env_at_start=lambda: _render_env(study_dir),
                    skip_reason=lambda: _render_refusal(study_dir),
                    log=os.path.join(logs, f"{label}.video.log"),
                    timeout=VIDEO_TIMEOUT_S,
                    grace=2.0,
                )
            )
    return jobs


_CHECK_FILES = ("gymnasium_eval.json", "gymnasium_episodes.npz")


def _diverged(run_dir: str) -> str | None:
    from rlbench import results

    if results.read_summary(run_dir)["final_return_mean"] is None:
        return "every seed diverged; no Gymnasium check or video"
    return None


def _check_workers(plan: Plan) -> int:
    """Processes for one run's Gymnasium check: its seeds in parallel on a share of the cores."""
    return max(1, min(plan.seeds, (os.cpu_count() or 2) // 4))


def _render_env(study_dir: str) -> dict:
    from rlbench import rendering, results

    found = results.read_json(os.path.join(study_dir, RENDER_FILE))
    return rendering.child_env(found["backend"]) if found.get("backend") else {}


def _render_refusal(study_dir: str) -> str | None:
    from rlbench import results

    found = results.read_json(os.path.join(study_dir, RENDER_FILE))
    return None if found.get("backend") else found.get("reason", "no renderer")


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
    from rlbench import jobs as jobs_lib
    from rlbench import mps, provenance, results

    say = lambda t: print(f"[study] {t}", file=sys.stderr, flush=True)
    echo = lambda t: print(t, file=sys.stderr, flush=True)
    todo = make_jobs(plan, built, study_dir)
    gpus = mps.gpus()
    t0 = time.perf_counter()
    counts: dict = {}
    with _mps_if(gpus, plan, say) as mps_env:
        slots, where = pools(plan, mps_env, gpus)
        say(f"study={plan.study}: {len(plan.runs)} runs x {plan.seeds} seeds, {where}; {study_dir}")
        on_end = lambda j, o: (line := describe_end(j, o, len(plan.runs), counts)) and say(line)
        sched = jobs_lib.Scheduler(slots, echo=echo, on_end=on_end)
        restore = jobs_lib.stop_on_signals(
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
    device = gpus[0]["name"] if gpus else "cpu"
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
            "timeline": timeline(todo, outcomes),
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
    restore = jobs_lib.stop_on_signals(sched, STOP_GRACE_S, say, f"resume={study_dir} writes it")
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


def _mps_if(gpus: list[dict], plan: Plan, say):
    """CUDA MPS for the study where it trains several runs at once on a GPU; else nothing."""
    from rlbench import mps

    if not gpus or plan.per_device == 1 or len(plan.runs) == 1:
        return contextlib.nullcontext(None)
    return mps.shared(say)


def start(argv: list[str]) -> dict:
    from datetime import datetime

    from rlbench import results, rundir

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


def main(argv: list[str] | None = None) -> None:
    from rlbench.launch import describe

    argv = list(sys.argv[1:] if argv is None else argv)
    if any(a in ("-h", "--help") for a in argv):
        print(__doc__)
        return
    try:
        record = start(argv)
    except KeyboardInterrupt:
        cli.fail("interrupted; finished runs and the last checkpoints are intact", 130)
    except Exception as e:
        message = describe(e)
        if message is None:
            raise
        cli.fail(message, 1 if isinstance(e, OSError) else 2)
    if record.get("failed"):
        sys.exit(1)


if __name__ == "__main__":
    main()
