"""The seed axis split over 4 (forced) CPU devices gives the same per-seed results and files."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

# one worker builds the module's 4-device run once for all its tests (pytest -n 2 --dist loadgroup)
pytestmark = pytest.mark.xdist_group("sharding")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="module")
def found(tmp_path_factory):
    out = tmp_path_factory.mktemp("sharded")
    env = {
        **os.environ,
        "JAX_PLATFORMS": "cpu",
        "XLA_FLAGS": "--xla_force_host_platform_device_count=4",
        "PYTHONPATH": ROOT,
    }
    proc = subprocess.run(
        [sys.executable, os.path.join(ROOT, "tests", "sharded_check.py"), str(out)],
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    line = [x for x in proc.stdout.splitlines() if x.startswith("FOUND ")][-1]
    return json.loads(line[len("FOUND ") :])


def test_four_devices_are_visible_and_used(found):
    assert found["device_count"] == 4
    assert found["shard_devices"] == 4 and found["shards"] == [1, 1, 1, 1]
    for algo in ("ppo", "sac"):
        assert found[algo]["seed_devices"] == 4


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_sharded_output_files_have_the_same_shape(found, algo):
    f = found[algo]
    assert f["keys_equal"] and f["summary_keys_equal"]
    for k, (a, b) in f["shapes"].items():
        assert a == b and a[0] == 4, k


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_sharded_training_matches_unsharded_per_seed(found, algo):
    # The partitioned program runs each seed on its own device with the same per-seed arithmetic;
    # only the batch width of the CPU kernels changes (4 seeds on one device vs 1 on each), which can
    # reorder float32 sums: last-bit differences, amplified a little by a few updates (the same
    # reasoning and tolerances as the vmap-versus-single-seed test). A seed mixed up with another
    # or a shared key errs by O(1).
    a, b = found[algo]["metrics_1"], found[algo]["metrics_4"]
    np.testing.assert_array_equal(a["env_steps"], b["env_steps"])
    np.testing.assert_array_equal(a["episodes"], b["episodes"])
    for k in ("return_mean", "eval_return", "policy_loss", "value_loss", "critic_loss", "q_mean"):
        if k in a:
            np.testing.assert_allclose(a[k], b[k], rtol=1e-2, atol=1e-3, err_msg=k)
    # and the seeds really are different trials
    r = np.asarray(b["return_mean"])
    assert not np.allclose(r[0], r[1])


def test_uneven_seeds_are_refused_before_anything_runs(found):
    msg = found["uneven_error"]
    assert msg and "seeds=6" in msg and "4 devices" in msg and "seeds=4 or seeds=8" in msg
    assert not found["bad_dir_created"]


def test_two_processes_as_two_hosts_match_one_process(tmp_path):
    """jax.distributed from JAX_COORDINATOR_ADDRESS/JAX_NUM_PROCESSES/JAX_PROCESS_ID: two local
    processes of 2 CPU devices each split 4 seeds; process 0 writes the files, and the per-seed
    results equal a one-process run's (same tolerance reasoning as above)."""
    import socket

    with socket.socket() as s:
        s.bind(("localhost", 0))
        port = s.getsockname()[1]
    args = ["algo=ppo", "env=pointmass", "seeds=4", "total_steps=4096", "checkpoint_every=0"]
    base = {**os.environ, "JAX_PLATFORMS": "cpu", "PYTHONPATH": ROOT}
    procs = []
    for i in range(2):
        env = {
            **base,
            "XLA_FLAGS": "--xla_force_host_platform_device_count=2",
            "JAX_COORDINATOR_ADDRESS": f"localhost:{port}",
            "JAX_NUM_PROCESSES": "2",
            "JAX_PROCESS_ID": str(i),
        }
        log = open(tmp_path / f"host{i}.log", "w")
        cmd = [sys.executable, "-m", "rlbench.run", *args, f"hydra.run.dir={tmp_path / 'two'}"]
        procs.append((subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT), log))
    for p, log in procs:
        p.wait(timeout=600)
        log.close()
    logs = [(tmp_path / f"host{i}.log").read_text()[-2000:] for i in range(2)]
    assert all(p.returncode == 0 for p, _ in procs), logs
    one = subprocess.run(
        [sys.executable, "-m", "rlbench.run", *args, f"hydra.run.dir={tmp_path / 'one'}"],
        env=base,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert one.returncode == 0, one.stderr[-2000:]
    two_s = json.loads((tmp_path / "two" / "summary.json").read_text())
    one_s = json.loads((tmp_path / "one" / "summary.json").read_text())
    assert two_s["device"]["process_count"] == 2 and two_s["device"]["seed_devices"] == 4
    # the tolerance of the test above: one process runs the 4 seeds as one batch on one device,
    # two processes 1 seed per device, so float32 sums may be reordered (CI saw 1.08e-3 relative
    # on one seed); the seeds differ from each other by more than that tolerance (checked), so a
    # seed mixed up with another still fails
    r = np.asarray(one_s["final_return_per_seed"])
    apart = np.abs(r[:, None] - r[None, :]) > 1e-2 * np.abs(r)[:, None]
    assert apart[~np.eye(len(r), dtype=bool)].all(), r
    np.testing.assert_allclose(two_s["final_return_per_seed"], r, rtol=1e-2)
