"""The job scheduler under the study and the GPU driver: order and slots, dependencies, output
with labels and marks, timeouts and stops that reach a whole process group, and what a study
plans on a CPU and on a GPU with and without MPS."""

import os
import signal
import subprocess
import sys
import time

from rlbench.analysis import timeline
from rlbench.studies import jobs, mps, steps
from rlbench.studies.plan import Plan

PY = sys.executable


def job(name, code, tmp_path, **kw):
    """A job running ``code`` that is done once it has written <tmp_path>/<name>."""
    marker = tmp_path / name
    return jobs.Job(
        name,
        [PY, "-c", f"{code}\nopen({str(marker)!r}, 'w').close()"],
        done=lambda: marker.exists(),
        **kw,
    )


def test_dependencies_slots_labels_and_marks(tmp_path):
    lines = []
    sched = jobs.Scheduler({"device": [{"SLOT": "a"}], "host": [{}, {}]}, echo=lines.append)
    todo = [
        job(
            "train",
            "import os; print('[rlbench] compiled in 0.1 s', os.environ['SLOT'])",
            tmp_path,
            label="run",
            marks={"compiled": "compiled in"},
        ),
        job(
            "check", "print('checked')", tmp_path, after=("train",), pool="host", label="run check"
        ),
        job("broken", "raise SystemExit(3)", tmp_path, pool="host"),
        job("after_broken", "print('never')", tmp_path, after=("broken",), pool="host"),
    ]
    out = sched.run(todo)
    assert out["train"].status == out["check"].status == "done"
    assert out["check"].started >= out["train"].ended
    assert "compiled" in out["train"].marks and out["train"].slot["SLOT"] == "a"
    assert "[run] compiled in 0.1 s a" in lines and "[run check] checked" in lines
    assert out["broken"].status == "failed" and out["broken"].returncode == 3
    assert out["after_broken"].status == "skipped" and "broken" in out["after_broken"].reason
    again = jobs.Scheduler({"device": [{}], "host": [{}]}).run(todo[:2])
    assert again["train"].status == again["check"].status == "done earlier"


def test_one_slot_runs_its_jobs_one_after_another(tmp_path):
    todo = [job(f"j{i}", "import time; time.sleep(0.3)", tmp_path) for i in range(3)]
    out = jobs.Scheduler({"device": [{}]}).run(todo)
    spans = sorted((o.started, o.ended) for o in out.values())
    assert all(a[1] <= b[0] for a, b in zip(spans, spans[1:], strict=False))


HANGS = """
import signal, subprocess, sys, time
signal.signal(signal.SIGTERM, signal.SIG_IGN)   # a child that ignores the polite request
subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])  # and a grandchild
print("started", flush=True)
time.sleep(600)
"""


def _group_gone(pgid: int) -> bool:
    """No live process is left in group ``pgid`` (zombies waiting for a reaper are dead)."""
    for entry in os.listdir("/proc"):
        try:
            stat = open(f"/proc/{entry}/stat").read()
        except (OSError, ValueError):
            continue
        fields = stat.rsplit(")", 1)[-1].split()
        if fields[0] != "Z" and int(fields[2]) == pgid:
            return False
    return True


def test_a_timeout_kills_the_whole_process_group(tmp_path):
    j = jobs.Job("stuck", [PY, "-c", HANGS], timeout=1.0, grace=1.0)
    t0 = time.monotonic()
    out = jobs.Scheduler({"device": [{}]}, echo=lambda _: None).run([j])["stuck"]
    assert out.status == "timed out" and time.monotonic() - t0 < 20
    time.sleep(0.5)
    assert _group_gone(out.pid)  # the grandchild too


def test_a_job_that_finishes_its_work_after_its_budget_s_sigterm_is_done(tmp_path):
    """A run told to stop at its budget ends its chunk in flight; where that chunk was its last,
    the job is done (and what waits on it runs), not timed out."""
    code = (
        "import signal, time\n"
        "signal.signal(signal.SIGTERM, lambda *a: None)\n"
        "time.sleep(2.0)"  # the last chunk, still running when the budget ends
    )
    j = job("last_chunk", code, tmp_path, timeout=0.5, grace=30.0)
    after = job("after", "pass", tmp_path, after=("last_chunk",))
    out = jobs.Scheduler({"device": [{}]}, echo=lambda _: None).run([j, after])
    assert out["last_chunk"].status == "done" and out["last_chunk"].returncode == 0
    assert out["after"].status == "done"
    stuck = jobs.Job("stuck", [PY, "-c", HANGS], timeout=0.5, grace=1.0)
    assert jobs.Scheduler({"device": [{}]}, echo=lambda _: None).run([stuck])["stuck"].status == (
        "timed out"
    )


def test_a_stop_ends_every_job_within_its_grace(tmp_path):
    sched = jobs.Scheduler({"device": [{}, {}]}, echo=lambda _: None)
    started = []
    sched.echo = lambda line: started.append(line)
    todo = [jobs.Job(f"stuck{i}", [PY, "-c", HANGS]) for i in range(2)]
    todo.append(jobs.Job("queued", [PY, "-c", "print(1)"]))

    def stop_when_started(signum, frame):
        sched.stop(1.0)

    old = signal.signal(signal.SIGALRM, stop_when_started)
    signal.setitimer(signal.ITIMER_REAL, 3.0)
    try:
        t0 = time.monotonic()
        out = sched.run(todo)
    finally:
        signal.signal(signal.SIGALRM, old)
    assert time.monotonic() - t0 < 15
    assert out["stuck0"].status == out["stuck1"].status == "stopped"
    assert out["queued"].status == "stopped" and out["queued"].started is None
    assert all(_group_gone(o.pid) for o in out.values() if o.pid)


def test_a_second_signal_aborts_a_study_like_process_at_once(tmp_path):
    """stop_on_signals: the first SIGTERM stops the jobs, a second exits 130 at once."""
    script = f"""
import sys
from rlbench.runtime import processes
from rlbench.studies import jobs
s = jobs.Scheduler({{"device": [{{}}]}})
processes.stop_on_signals(s, 60.0, lambda t: print(t, file=sys.stderr, flush=True), "resume=X")
s.run([jobs.Job("stuck", [sys.executable, "-c", {HANGS!r}])])
"""
    p = subprocess.Popen([PY, "-c", script], stderr=subprocess.PIPE, text=True)
    line = ""
    while "started" not in line:
        line = p.stderr.readline()
    p.send_signal(signal.SIGTERM)
    time.sleep(0.5)
    t0 = time.monotonic()
    p.send_signal(signal.SIGTERM)
    assert p.wait(timeout=10) == 130 and time.monotonic() - t0 < 5
    err = p.stderr.read()
    assert "resume=X" in err and "aborted" in err


def test_pools_on_a_cpu_and_on_a_gpu_with_and_without_mps(monkeypatch):
    monkeypatch.delenv("XLA_PYTHON_CLIENT_MEM_FRACTION", raising=False)
    runs = {f"r{i}": [] for i in range(6)}
    plan = Plan("p", 2, 2, None, True, runs)
    slots, where = steps.pools(plan, None, [])
    assert len(slots["device"]) == 1 and where == "1 at a time on the CPU"
    assert all(s == {"JAX_PLATFORMS": "cpu"} for s in slots["host"])
    # on a CPU, as many checks and videos at once as runs trained at once (the quick study's 2)
    monkeypatch.setattr(steps.os, "cpu_count", lambda: 2)
    slots, _ = steps.pools(Plan("p", 2, 2, None, True, runs, per_device=2), None, [])
    assert len(slots["device"]) == 2 and len(slots["host"]) == 2
    assert len(steps.pools(plan, None, [])[0]["host"]) == 1
    gpu = [{"index": 3, "name": "NVIDIA H100", "memory_mib": "81559"}]
    slots, where = steps.pools(plan, {"CUDA_MPS_PIPE_DIRECTORY": "/p"}, gpu)
    assert len(slots["device"]) == 6 and "under CUDA MPS" in where
    assert slots["device"][0] == {
        "CUDA_MPS_PIPE_DIRECTORY": "/p",
        "XLA_PYTHON_CLIENT_MEM_FRACTION": "0.150",
        "CUDA_VISIBLE_DEVICES": "3",
    }
    slots, where = steps.pools(plan, None, gpu)  # time-sliced processes lose: one at a time
    assert slots["device"] == [{"CUDA_VISIBLE_DEVICES": "3"}] and "no MPS" in where
    two = [gpu[0], {**gpu[0], "index": 4}]
    slots, _ = steps.pools(Plan("p", 2, 2, None, True, runs, per_device=2), {}, two)
    assert sorted(s["CUDA_VISIBLE_DEVICES"] for s in slots["device"]) == ["3", "3", "4", "4"]


def test_no_gpu_is_seen_where_jax_is_told_to_use_the_cpu(monkeypatch):
    monkeypatch.setenv("JAX_PLATFORMS", "cpu")
    assert mps.gpus() == []


def test_timeline_bars_split_training_at_the_end_of_compiling():
    row = {"queued": 0.0, "train": [2.0, 10.0], "compiled": 4.0, "check": [10.5, 12.0]}
    assert timeline.bars(row) == [
        ("waiting", 0.0, 2.0),
        ("compile", 2.0, 4.0),
        ("train", 4.0, 10.0),
        ("check", 10.5, 12.0),
    ]
