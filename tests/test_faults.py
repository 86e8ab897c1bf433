"""Faults a run directory must survive: a second writer, reuse, resume with overrides or after
a finished run, damaged checkpoints and policies, Ctrl-C during compilation, a stop before the
first checkpoint, a full disk, and a run whose seeds all diverged."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

from rlbench.storage import checkpoint, results
from tests.test_run import PPO as RUN_PPO

pytestmark = pytest.mark.xdist_group("faults")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# test_run's probe run, shorter: the faults need a run, not its length
PPO = ["total_steps=12000" if o.startswith("total_steps=") else o for o in RUN_PPO]


def cli(args, cwd=None, wait=True, module="rlbench.run", log=None):
    env = {**os.environ, "JAX_PLATFORMS": "cpu", "PYTHONPATH": ROOT}
    cmd = [sys.executable, "-m", module, *args]
    if wait:
        return subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600, cwd=cwd)
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, cwd=cwd)


def wait_for(predicate, proc, seconds=300):
    deadline = time.time() + seconds
    while time.time() < deadline and proc.poll() is None and not predicate():
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before the moment the test needs"


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    d = str(tmp_path_factory.mktemp("finished") / "run")
    out = cli([*PPO, f"hydra.run.dir={d}"])
    assert out.returncode == 0, out.stderr[-2000:]
    return d


def test_a_second_process_on_a_running_directory_is_refused(tmp_path):
    d = str(tmp_path / "run")
    # long enough that the first run is still writing when the second one starts; stopped below
    long_run = ["total_steps=50000000" if o.startswith("total_steps=") else o for o in PPO]
    with open(tmp_path / "log", "w") as log:
        proc = cli([*long_run, f"hydra.run.dir={d}"], wait=False, log=log)
        try:
            wait_for(lambda: checkpoint.exists(os.path.join(d, "checkpoint")), proc)
            second = cli([f"resume={d}"])
            still_running = proc.poll() is None
        finally:
            proc.send_signal(signal.SIGINT)
            code = proc.wait(timeout=300)
    assert still_running, "the first run ended before the second one was checked"
    assert second.returncode == 2 and f"{d} is being written by process" in second.stderr
    assert "Traceback" not in second.stderr
    text = open(tmp_path / "log").read()
    assert code == 0 and "Traceback" not in text, text[-2000:]  # the first run was not disturbed
    assert checkpoint.latest(os.path.join(d, "checkpoint")) is not None


def test_resuming_a_finished_run_changes_nothing(finished, entry):
    before = {n: os.path.getmtime(os.path.join(finished, n)) for n in os.listdir(finished)}
    out = entry("rlbench.run", [f"resume={finished}"])
    assert out.returncode == 0 and "is complete" in out.stdout
    after = {n: os.path.getmtime(os.path.join(finished, n)) for n in os.listdir(finished)}
    assert {k: v for k, v in after.items() if k != ".lock"} == {
        k: v for k, v in before.items() if k != ".lock"
    }


def test_total_steps_extends_a_run_and_the_first_command_is_kept(finished, tmp_path, entry):
    """Extending a finished run runs the program it compiled before (the run's length is an
    argument of its chunks, not a constant), so it prints no compile line, only the load from
    the compilation cache; its metrics and policy equal those of a run made with that length
    from the start (its first length, 30 iterations, is a multiple of eval_every, so the forced
    last evaluation of the first run is one the longer run makes too)."""
    import numpy as np

    d = str(tmp_path / "extended")
    shutil.copytree(finished, d)
    out = cli([f"resume={d}", "total_steps=15600"])
    assert out.returncode == 0, out.stderr[-2000:]
    assert "compiled in" not in out.stderr and "compiling" not in out.stderr, out.stderr[-2000:]
    assert "loaded from the compilation cache" in out.stderr
    s = results.read_summary(d)
    assert s["complete"] and s["iterations"] == 39 and s["iterations_planned"] == 39
    assert s["command"].startswith("python -m rlbench.run algo=ppo")
    assert len(s["resumed"]) == 1 and "total_steps=15600" in s["resumed"][0]["command"]
    whole = str(tmp_path / "whole")
    longer = ["total_steps=15600" if o.startswith("total_steps=") else o for o in PPO]
    out = cli([*longer, f"hydra.run.dir={whole}"])
    assert out.returncode == 0, out.stderr[-2000:]
    got, want = results.read_metrics(d), results.read_metrics(whole)
    assert got["env_steps"].shape == (2, 39)
    for k in want:
        if k != "wall_seconds":
            np.testing.assert_array_equal(got[k], want[k], err_msg=k)
    with (
        open(os.path.join(d, "policy.msgpack"), "rb") as a,
        open(os.path.join(whole, "policy.msgpack"), "rb") as b,
    ):
        assert a.read() == b.read()
    out = entry("rlbench.run", [f"resume={d}", "total_steps=4000"])
    assert out.returncode == 2 and "total_steps" in out.stderr


def _break(d, how):
    step = checkpoint.latest(os.path.join(d, "checkpoint"))
    if how == "truncated":
        for root, _, files in os.walk(step):
            for f in files:
                path = os.path.join(root, f)
                with open(path, "r+b") as fh:
                    fh.truncate(max(0, os.path.getsize(path) // 3))
    elif how == "config edited":
        text = open(os.path.join(d, "config.yaml")).read().replace("seeds: 2", "seeds: 3")
        open(os.path.join(d, "config.yaml"), "w").write(text)
    elif how == "other algorithm":
        text = open(os.path.join(d, "config.yaml")).read().replace("name: ppo", "name: ppo_base")
        text = text.replace("variant: gae", "variant: base")
        open(os.path.join(d, "config.yaml"), "w").write(text)


@pytest.mark.parametrize("how", ["truncated", "config edited", "other algorithm"])
def test_a_damaged_or_mismatched_checkpoint_is_refused_before_compiling(
    finished, tmp_path, how, entry
):
    d = str(tmp_path / "broken")
    shutil.copytree(finished, d)
    os.remove(os.path.join(d, "summary.json"))  # an unfinished run, so resume restores
    _break(d, how)
    out = entry("rlbench.run", [f"resume={d}"])
    assert out.returncode == 2, out.stderr[-2000:]
    assert "checkpoint" in out.stderr, out.stderr
    assert "compiling" not in out.stderr
    assert out.seconds < 60


@pytest.mark.parametrize("how", ["garbage", "truncated", "another run's"])
def test_a_damaged_policy_file_is_named(finished, tmp_path, how, entry):
    d = str(tmp_path / "policy")
    shutil.copytree(finished, d, ignore=shutil.ignore_patterns("checkpoint"))
    path = os.path.join(d, results.POLICY_FILE)
    if how == "garbage":
        open(path, "wb").write(b"\x00\x01 not a policy")
    elif how == "truncated":
        data = open(path, "rb").read()
        open(path, "wb").write(data[: len(data) // 2])
    else:
        text = open(os.path.join(d, "config.yaml")).read()
        open(os.path.join(d, "config.yaml"), "w").write(text.replace("- 64\n", "- 32\n", 1))
    out = entry("rlbench.evaluate", [d])
    assert out.returncode == 2 and results.POLICY_FILE in out.stderr, out.stderr[-1500:]


def test_ctrl_c_during_compilation_ends_in_one_line_and_resume_starts_over(tmp_path):
    d = str(tmp_path / "interrupted")
    log_path = tmp_path / "log"
    env_cache = {"RLBENCH_COMPILATION_CACHE": "off"}  # a real compile, long enough to interrupt
    os.environ.update(env_cache)
    try:
        with open(log_path, "w") as log:
            proc = cli([*PPO, f"hydra.run.dir={d}"], wait=False, log=log)
            wait_for(lambda: "compiling" in open(log_path).read(), proc)
            proc.send_signal(signal.SIGINT)
            code = proc.wait(timeout=300)
    finally:
        os.environ.pop("RLBENCH_COMPILATION_CACHE")
    text = open(log_path).read()
    assert code == 0 and "Traceback" not in text, text[-2000:]
    assert "stopped before the first chunk" in text
    assert not os.path.exists(os.path.join(d, "summary.json"))
    out = cli([f"resume={d}"])
    assert out.returncode == 0, out.stderr[-2000:]
    assert "starting from the beginning" in out.stderr
    assert results.read_summary(d)["complete"]


def test_a_second_ctrl_c_aborts_at_once_with_one_line(tmp_path, monkeypatch):
    d = str(tmp_path / "aborted")
    log_path = tmp_path / "log"
    # a real compile, long enough to interrupt (this run's program is in the tests' cache)
    monkeypatch.setenv("RLBENCH_COMPILATION_CACHE", "off")
    with open(log_path, "w") as log:
        proc = cli([*PPO, f"hydra.run.dir={d}"], wait=False, log=log)
        wait_for(lambda: "compiling" in open(log_path).read(), proc)
        proc.send_signal(signal.SIGINT)
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        code = proc.wait(timeout=60)
    text = open(log_path).read()
    assert code == 130 and "aborted" in text and "Traceback" not in text, text[-2000:]


def test_a_full_disk_ends_in_one_line_with_the_last_checkpoint_intact(finished, tmp_path):
    mnt = tmp_path / "small_disk"
    mnt.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=8m", "tmpfs", str(mnt)])
    if mounted.returncode != 0:
        pytest.skip("a tmpfs cannot be mounted here (needs root)")
    try:
        d = str(mnt / "run")
        shutil.copytree(finished, d, ignore=shutil.ignore_patterns("tb", "policy.msgpack"))
        os.remove(os.path.join(d, "summary.json"))
        step_before = checkpoint.latest(os.path.join(d, "checkpoint"))
        filler = mnt / "filler"
        free = shutil.disk_usage(mnt).free
        filler.write_bytes(b"\0" * max(0, free - 40_000))  # room for little more than metrics
        out = cli([f"resume={d}", "total_steps=36000"])
        assert out.returncode == 1, out.stderr[-2000:]
        assert "disk full" in out.stderr and "Traceback" not in out.stderr, out.stderr[-2000:]
        assert checkpoint.latest(os.path.join(d, "checkpoint")) == step_before
        filler.unlink()
        out = cli([f"resume={d}"])
        assert out.returncode == 0, out.stderr[-2000:]
        assert results.read_summary(d)["complete"]
    finally:
        subprocess.run(["umount", str(mnt)])


def test_a_report_of_a_run_whose_seeds_all_diverged(finished, tmp_path):
    import numpy as np

    d = str(tmp_path / "diverged")
    shutil.copytree(finished, d, ignore=shutil.ignore_patterns("checkpoint"))
    m = results.read_metrics(d)
    m["diverged"] = np.ones_like(m["diverged"])
    results.atomic_write(os.path.join(d, "metrics.csv"), results.metrics_csv(m))
    s = results.read_summary(d)
    s.update(final_return_per_seed=[None, None], final_return_mean=None, final_return_std=None)
    s["diverged_seeds"] = [0, 1]
    results.write_json(os.path.join(d, "summary.json"), s)
    out = cli([d, finished, "--out", str(tmp_path / "report")], module="rlbench.report")
    assert out.returncode == 0, out.stderr[-2000:]
    text = open(tmp_path / "report" / "report.md").read()
    assert "every seed diverged" in text
    json.loads(open(os.path.join(d, "summary.json")).read())  # still valid JSON


def test_a_late_callback_onto_a_closed_loop_is_dropped_and_other_errors_are_not(capsys):
    """What tensorstore does when a failed save's loop is closed: it calls the loop's
    call_soon_threadsafe from native code, and the RuntimeError reaches sys.excepthook. The
    entry points' hook drops exactly that; another error, or the same message raised from
    Python code, still prints."""
    import asyncio
    import ctypes

    from rlbench.runtime import noise as console

    loop = asyncio.new_event_loop()
    loop.close()
    call = ctypes.pythonapi.PyObject_CallObject
    call.restype, call.argtypes = ctypes.py_object, [ctypes.py_object, ctypes.py_object]
    try:
        call(loop.call_soon_threadsafe, (print,))  # a callable invoked from C, as tensorstore does
    except RuntimeError as e:
        late = (type(e), e, e.__traceback__.tb_next)  # the frames from the C call down
    assert console.is_closed_loop_callback(*late)
    try:
        loop.call_soon_threadsafe(print)  # from Python code: the traceback starts here
    except RuntimeError as e:
        from_python = (type(e), e, e.__traceback__)
    assert not console.is_closed_loop_callback(*from_python)
    previous = sys.excepthook
    try:
        console.drop_closed_loop_callbacks()
        console.drop_closed_loop_callbacks()  # once only, however often the entry points call it
        assert sys.excepthook._rlbench_closed_loop_filter
        sys.excepthook(*late)
        assert capsys.readouterr().err == ""
        sys.excepthook(*from_python)
        err = capsys.readouterr().err
        assert "Event loop is closed" in err and "Traceback" in err
        sys.excepthook(ValueError, ValueError("another error"), None)
        assert "another error" in capsys.readouterr().err
    finally:
        sys.excepthook = previous


LATE_CALLBACKS = """
import asyncio, concurrent.futures, sys, threading
from rlbench.runtime import noise as console
loop = asyncio.new_event_loop()
loop.close()
console.drop_closed_loop_callbacks()
t = threading.Thread(target=loop.call_soon_threadsafe, args=(print,))
t.start(); t.join()
with concurrent.futures.ThreadPoolExecutor(1) as pool:
    f = pool.submit(lambda: None)
    f.result()
    f.add_done_callback(lambda _: loop.call_soon_threadsafe(print))
print("late callbacks posted", file=sys.stderr, flush=True)
t = threading.Thread(target=lambda: 1 / 0)
t.start(); t.join()
"""


def test_a_late_callback_from_a_thread_or_a_future_prints_nothing():
    """The same late callback from a worker thread (threading.excepthook) or a future's
    done-callback (the concurrent.futures logger) is dropped too; another error in a thread
    still prints (in a fresh interpreter: pytest keeps thread exceptions for itself)."""
    out = subprocess.run(
        [sys.executable, "-c", LATE_CALLBACKS], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    before, _, after = out.stderr.partition("late callbacks posted")
    assert "Event loop is closed" not in out.stderr and "Traceback" not in before, out.stderr
    assert "ZeroDivisionError" in after
