"""The command line end to end on the probe task: outputs, clean stops, and resume after a kill."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import jax
import numpy as np
import pytest

from rlbench.storage import checkpoint, results

# one worker runs the full run once for all its tests (pytest -n 2 --dist loadgroup)
pytestmark = pytest.mark.xdist_group("run")

PPO = [
    "algo=ppo",
    "env=pointmass",
    "seeds=2",
    "total_steps=24000",
    "algo.num_envs=4",
    "algo.rollout_steps=100",
    "algo.num_minibatches=4",
    "algo.num_epochs=2",
    "algo.eval_every=5",
    "chunk_iterations=3",
]


def run(args, run_dir, wait=True):
    cmd = [sys.executable, "-m", "rlbench.run", *args, f"hydra.run.dir={run_dir}"]
    env = {**os.environ, "JAX_PLATFORMS": "cpu"}
    if wait:
        return subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    # a file, not a pipe: nobody reads a pipe while the test waits, and a full pipe blocks the run
    os.makedirs(run_dir, exist_ok=True)
    log = open(os.path.join(os.path.dirname(run_dir), os.path.basename(run_dir) + ".log"), "w")
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)


@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    d = str(tmp_path_factory.mktemp("full"))
    out = run(PPO, d)
    assert out.returncode == 0, out.stderr[-3000:]
    return d, out


def test_a_run_leaves_every_output(full_run):
    d, out = full_run
    for name in ("config.yaml", "metrics.csv", "summary.json"):
        assert os.path.getsize(os.path.join(d, name)) > 0, name
    assert len(os.listdir(os.path.join(d, "tb"))) == 2  # one TensorBoard run per seed
    assert os.listdir(os.path.join(d, "checkpoint"))
    s = results.read_summary(d)
    assert s["complete"] and s["seeds"] == 2 and len(s["final_return_per_seed"]) == 2
    for key in (
        "compile_seconds",
        "run_seconds",
        "env_steps_per_second",
        "device",
        "versions",
        "git_revision",
        "final_return_mean",
        "final_return_std",
    ):
        assert key in s, key
    m = results.read_metrics(d)
    assert m["return_mean"].shape == (2, 60)
    assert "cpu" in out.stderr and "env steps/s" in out.stderr  # device named, progress shown


def tensorboard_scalars(seed_dir: str) -> dict:
    """{tag: [(step, value)]} of a TensorBoard run directory's event files, read as TFRecords
    (8-byte length, 4-byte CRC, the Event, 4-byte CRC) without TensorBoard."""
    import struct

    from tensorboardX.proto.event_pb2 import Event

    out = {}
    for name in sorted(os.listdir(seed_dir)):
        data = open(os.path.join(seed_dir, name), "rb").read()
        at = 0
        while at < len(data):
            (length,) = struct.unpack("<Q", data[at : at + 8])
            event = Event.FromString(data[at + 12 : at + 12 + length])
            at += 12 + length + 4
            for v in event.summary.value:
                out.setdefault(v.tag, []).append((event.step, v.simple_value))
    return out


def test_tensorboard_holds_each_seeds_metrics_at_their_env_steps(full_run):
    d, _ = full_run
    m = results.read_metrics(d)
    for s in range(2):
        tb = tensorboard_scalars(os.path.join(d, "tb", f"seed_{s}"))
        steps = [int(x) for x in m["env_steps"][s]]
        assert [step for step, _ in tb["return_mean"]] == steps
        np.testing.assert_allclose([v for _, v in tb["return_mean"]], m["return_mean"][s])


def test_a_run_without_tensorboardx_writes_no_events(tmp_path, monkeypatch):
    """tensorboardX is optional at run time: without it the TensorBoard sink takes metrics and
    closes, writing nothing."""
    from rlbench.training.sinks import TensorBoard

    monkeypatch.setitem(sys.modules, "tensorboardX", None)
    monkeypatch.setitem(sys.modules, "tensorboardX.event_file_writer", None)
    tb = TensorBoard(str(tmp_path), 2)
    tb.add({"env_steps": np.ones((2, 3)), "return_mean": np.zeros((2, 3))})
    tb.close()
    assert not os.path.exists(tmp_path / "tb")


def test_the_policy_reads_the_same_from_the_checkpoint(full_run, tmp_path):
    """Without policy.msgpack, evaluation reads the policy from the newest checkpoint, into a
    state known only by its shapes (jax.eval_shape: nothing is compiled or run to read it)."""
    from rlbench.evaluation.loading import load_run

    d, _ = full_run
    only_ckpt = tmp_path / "only_checkpoint"
    shutil.copytree(d, only_ckpt, ignore=shutil.ignore_patterns(results.POLICY_FILE))
    assert not (only_ckpt / results.POLICY_FILE).exists()
    from_file, from_ckpt = load_run(d).policy, load_run(str(only_ckpt)).policy
    leaves = jax.tree.leaves(from_file)
    assert leaves
    for a, b in zip(leaves, jax.tree.leaves(from_ckpt), strict=True):  # same number of leaves
        assert a.shape[0] == 2  # [seeds, ...]
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))


def test_resume_after_sigkill_matches_an_uninterrupted_run(full_run, tmp_path):
    d_full, _ = full_run
    d = str(tmp_path / "killed")
    proc = run(PPO, d, wait=False)
    ckpt = os.path.join(d, "checkpoint")
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        # a complete checkpoint: orbax writes under a temporary step_* name, then renames it
        if checkpoint.exists(ckpt):
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the run finished before it could be killed"
    time.sleep(np.random.default_rng().uniform(0.0, 1.5))  # somewhere in a later chunk
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    resumed = run([f"resume={d}"], d)
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    assert "resumed at iteration" in resumed.stderr
    a, b = results.read_metrics(d_full), results.read_metrics(d)
    assert set(a) == set(b)
    for k in a:
        if k != "wall_seconds":  # a timing, not a result
            np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    assert np.all(np.diff(b["wall_seconds"], axis=1) > 0)
    assert (
        results.read_summary(d)["final_return_per_seed"]
        == results.read_summary(d_full)["final_return_per_seed"]
    )


def test_sigterm_stops_cleanly_and_keeps_what_was_written(tmp_path):
    d = str(tmp_path / "term")
    proc = run(PPO, d, wait=False)
    metrics = os.path.join(d, "metrics.csv")
    deadline = time.time() + 300
    while time.time() < deadline and not os.path.exists(metrics) and proc.poll() is None:
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=300) == 0
    s = json.load(open(os.path.join(d, "summary.json")))
    assert not s["complete"] and 0 < s["iterations"] < s["iterations_planned"]
    assert results.read_metrics(d)["env_steps"].shape[1] == s["iterations"]


def test_invalid_config_fails_fast_with_the_field(tmp_path, entry):
    bad = f"hydra.run.dir={tmp_path / 'bad'}"
    out = entry("rlbench.run", ["algo=ppo", "algo.num_minibatches=7", bad])
    assert out.returncode == 2 and not (tmp_path / "bad").exists()
    assert "algo.num_minibatches" in out.stderr and "divisor" in out.stderr


@pytest.mark.parametrize(
    "iterations, expected",
    [(488, 8), (156, 6), (78, 3), (100, 5), (4, 1), (1, 1), (487, 25)],
)
def test_automatic_chunks_are_equal_where_a_divisor_fits(iterations, expected):
    """chunk_iterations=0 splits a run into equal chunks (one compiled program) when a divisor
    gives 20 to 80 of them: 1M PPO steps (488 iterations) in 61 chunks of 8, not 19 of 25 and a
    second program for the last 13. A prime count keeps 20 chunks, the last one shorter."""
    from rlbench.training.driver import auto_chunk

    n = auto_chunk(iterations)
    assert n == expected
    if iterations == 487:
        assert iterations % n != 0 and -(-iterations // n) == 20
    else:
        assert iterations % n == 0 and (iterations < 20 or 20 <= iterations // n <= 80)
