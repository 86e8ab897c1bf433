"""The whole study in one command: ``python -m rlbench.study study=paper|tuned|quick [seeds=N]
[out_dir=DIR] [algo.*=... env.*=...]`` (``rlbench-study`` once installed).

A study is a set of runs (``configs/study/<name>.yaml``: a label and the ``rlbench.run``
overrides of each). It writes ``<out_dir>/<date>/<time>_<study>/``: one run directory per
configuration (the layout ``rlbench.run`` writes), each run's Gymnasium check and video mosaic,
then one ``report.md`` with its figures that answers the study. Every run is composed and checked
before anything is created. Runs go one after another on one device and one per device where
there are several. Ctrl-C or SIGTERM stops after the chunk in flight; ``resume=STUDY_DIR``
keeps finished runs, continues unfinished ones from their checkpoints, and recomputes nothing.
"""

from __future__ import annotations

import os
import queue
import sys
import threading
import time

import numpy as np

from rlbench import cli
from rlbench.study_plan import Plan, check, make_plan, parse

STUDY_FILE = "study.json"


class Estimate:
    """The study's time left: each pending run's steps at the pace of the finished ones of its
    algorithm (of any, before one has finished), plus what the current run says it needs."""

    def __init__(self, built: dict):
        self.work = {
            k: r.seeds * a.num_iterations * a.steps_per_iteration for k, (r, a) in built.items()
        }
        self.algo = {k: r.algo for k, (r, _) in built.items()}
        self.rate: dict[str, float] = {}
        self.pending = set(built)

    def finished(self, label: str, seconds: float) -> None:
        self.pending.discard(label)
        if seconds > 0:
            self.rate[self.algo[label]] = self.work[label] / seconds

    def left(self) -> float | None:
        if not self.rate:
            return None
        mean = sum(self.rate.values()) / len(self.rate)
        return sum(self.work[k] / self.rate.get(self.algo[k], mean) for k in self.pending)


def train_run(label, run_cfg, algo_cfg, run_dir, flag, devices, command, estimate) -> dict:
    """One run of the study, new or resumed; its summary ({} if stopped before a chunk)."""
    from rlbench import driver, results, rundir
    from rlbench.console import Console

    resume = os.path.exists(os.path.join(run_dir, "config.yaml"))
    if resume and os.path.exists(os.path.join(run_dir, "summary.json")):
        s = results.read_summary(run_dir)
        if s.get("complete"):
            return s
    prepared = driver.prepare(run_cfg, algo_cfg, devices)
    claim = rundir.claim_existing(run_dir) if resume else rundir.claim_new(run_dir, False)
    console = Console(os.path.join(run_dir, "run.log"), prefix=f"[{label}] ")
    console.suffix = lambda: _left_text(estimate)
    try:
        t0 = time.perf_counter()
        summary = driver.execute(
            run_cfg, algo_cfg, run_dir, console, resume, command, flag, prepared
        )
        if summary.get("complete"):
            estimate.finished(label, time.perf_counter() - t0)
    finally:
        claim.release(keep=True)
    return summary


def _left_text(estimate: Estimate) -> str:
    left = estimate.left()
    return "" if left is None else f" | study: ~{left / 60:.0f} min more after this run"


def after_run(label: str, run_dir: str, plan: Plan, say) -> dict | None:
    """The run's Gymnasium check (its final policies in Gymnasium itself, beside each seed's
    final evaluation in training) and a video mosaic of the episodes Gymnasium played, each
    unless already there. -> those episodes, for the report's gait labels (None where none)."""
    from rlbench import evaluate, results, video
    from rlbench.envs import GYMNASIUM_IDS

    s = results.read_summary(run_dir)
    if s["final_return_mean"] is None:
        say(f"{label}: every seed diverged; no Gymnasium check or video")
        return None
    if s["env"] not in GYMNASIUM_IDS:
        return None
    run = evaluate.load_run(run_dir)
    final = np.asarray(s["final_return_per_seed"], float)[:, None]
    _, episodes = evaluate.gymnasium_check(
        run, plan.episodes, 12345, lambda t: say(f"{label}: {t}"), final
    )
    if plan.videos and not os.path.exists(os.path.join(run_dir, "videos", "mosaic.mp4")):
        try:
            video.write_videos(
                run, plan.video_steps, say=lambda t: say(f"{label} video: {t}"), rollout=episodes
            )
        except Exception as e:  # noqa: BLE001 - no OpenGL here (MUJOCO_GL), no ffmpeg: say so
            say(
                f"{label}: video skipped ({cli.first_line(e)}); set MUJOCO_GL=egl (GPU) or "
                "osmesa (CPU, Debian's libosmesa6) and ffmpeg"
            )
    return episodes


def execute(plan: Plan, study_dir: str, command: str, resumed: bool) -> dict:
    """Train every run (one worker per device), check and film each, then write the report."""
    from rlbench.console import quiet

    quiet()
    import jax

    from rlbench import driver, provenance, report, results
    from rlbench.launch import configure_process

    built = check(plan)
    configure_process(next(iter(built.values()))[0])
    say = lambda t: print(f"[study] {t}", file=sys.stderr, flush=True)
    estimate = Estimate(built)
    devices = jax.local_devices()
    workers = min(len(devices) * plan.per_device, len(built))
    say(
        f"study={plan.study}: {len(built)} runs x {plan.seeds} seeds, {workers} at a time on "
        f"{len(devices)} x {devices[0].device_kind}; writing {study_dir}"
    )
    t0 = time.perf_counter()
    jobs: queue.Queue = queue.Queue()
    for i, label in enumerate(built):
        jobs.put((i, label))
    errors: list[BaseException] = []
    rollouts_of: dict = {}

    def worker(device, flag):
        while not flag.stop and not errors:
            try:
                i, label = jobs.get_nowait()
            except queue.Empty:
                return
            run_cfg, algo_cfg = built[label]
            run_dir = os.path.join(study_dir, label)
            say(f"run {i + 1}/{len(built)}: {label} ({run_cfg.algo} on {run_cfg.env.name})")
            run_command = " ".join(["python -m rlbench.run", *plan.runs[label]])
            try:
                summary = train_run(
                    label, run_cfg, algo_cfg, run_dir, flag, [device], run_command, estimate
                )
                if summary.get("complete") and not flag.stop:
                    rollouts_of[run_dir] = after_run(label, run_dir, plan, say)
            except BaseException as e:  # noqa: BLE001 - raised again in the main thread
                errors.append(e)

    with driver.stop_requests(say) as flag:
        if workers == 1:
            worker(devices[0], flag)
        else:
            slots = [devices[i % len(devices)] for i in range(workers)]
            threads = [threading.Thread(target=worker, args=(d, flag)) for d in slots]
            for t in threads:
                t.start()
            for t in threads:
                while t.is_alive():
                    t.join(timeout=0.5)  # short waits: Ctrl-C reaches the handler at once
    if errors:
        raise errors[0]
    train_seconds = time.perf_counter() - t0
    complete = all(
        os.path.exists(os.path.join(study_dir, k, "summary.json"))
        and results.read_summary(os.path.join(study_dir, k)).get("complete")
        for k in built
    )
    record = results.read_json(os.path.join(study_dir, STUDY_FILE))
    record.setdefault("sessions", []).append(
        {
            "command": command,
            "resumed": resumed,
            "date": provenance.now(),
            "seconds": train_seconds,
            "device": devices[0].device_kind,
            "workers": workers,
            "complete": complete,
        }
    )
    if not complete:
        results.write_json(os.path.join(study_dir, STUDY_FILE), record)
        say(f"stopped; resume={study_dir} continues it (finished runs are kept)")
        return record
    say("writing the report")
    run_dirs = [os.path.join(study_dir, k) for k in built]
    report.write_report(run_dirs, study_dir, True, None, say, record, rollouts_of)
    record["wall_seconds"] = time.perf_counter() - t0
    results.write_json(os.path.join(study_dir, STUDY_FILE), record)
    say(f"done in {record['wall_seconds'] / 60:.1f} min: {os.path.join(study_dir, 'report.md')}")
    return record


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
        check(plan)
        claim = rundir.claim_existing(study_dir, marker=STUDY_FILE)
    else:
        plan = make_plan(own, extra)
        check(plan)
        stamp = datetime.now().strftime("%Y-%m-%d/%H-%M-%S")
        study_dir = os.path.join(own.get("out_dir", "studies"), f"{stamp}_{plan.study}")
        claim = rundir.claim_new(study_dir, default_name=True)
        study_dir = claim.path
        results.write_json(
            os.path.join(study_dir, STUDY_FILE), {"plan": plan.to_json(), "command": command}
        )
    try:
        return execute(plan, study_dir, command, bool(own.get("resume")))
    finally:
        claim.release()


def main(argv: list[str] | None = None) -> None:
    from rlbench.launch import describe

    argv = list(sys.argv[1:] if argv is None else argv)
    if any(a in ("-h", "--help") for a in argv):
        print(__doc__)
        return
    try:
        start(argv)
    except KeyboardInterrupt:
        cli.fail("interrupted; finished runs and the last checkpoints are intact", 130)
    except Exception as e:
        message = describe(e)
        if message is None:
            raise
        cli.fail(message, 1 if isinstance(e, OSError) else 2)


if __name__ == "__main__":
    main()
