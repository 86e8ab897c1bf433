"""The whole study in one command: the quick study's report answers it from its run files; a
study of its own puts one run on each device, stops cleanly and resumes without recomputing."""

import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from rlbench import report, results

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def study(args, cwd, extra_env=None, wait=True, log=None):
    env = {**os.environ, "JAX_PLATFORMS": "cpu", "PYTHONPATH": ROOT, **(extra_env or {})}
    cmd = [sys.executable, "-m", "rlbench.study", *args]
    if wait:
        return subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=1200)
    return subprocess.Popen(cmd, cwd=cwd, env=env, stdout=log, stderr=subprocess.STDOUT)


def only_study_dir(root):
    [d] = [
        os.path.join(dp, n)
        for dp, dn, _ in os.walk(root)
        for n in dn
        if n.endswith(("_quick", "_probes"))
    ]
    return d


def check_quick_study(root) -> None:
    """The quick study under ``root`` (README's main job, run by tests/test_install.py from the
    installed wheel): every section of its report, and its numbers against the run files."""
    d = only_study_dir(root)
    text = open(os.path.join(d, "report.md")).read()
    for heading in (
        "## Training curves",
        "## Final returns",
        "## Does SAC beat PPO?",
        "## Compute cost",
        "## The same policies in Gymnasium",
        "## Gaits",
    ):
        assert heading in text, heading
    assert "Study `quick`: 2 runs x 2 seeds" in text
    for label in ("ppo_halfcheetah", "sac_halfcheetah"):
        run = os.path.join(d, label)
        s = results.read_summary(run)
        assert s["complete"] and s["seeds"] == 2
        final = np.asarray(s["final_return_per_seed"], float)
        row = re.search(
            rf"\| {label} \| \w+ \| halfcheetah \| 2 \| ([-\d.,]+) ± ([\d.,]+) \|", text
        )
        assert row, label
        mean, std = (float(x.replace(",", "")) for x in row.groups())
        assert abs(mean - final.mean()) <= 0.05 and abs(std - final.std()) <= 0.05
        g = results.read_json(os.path.join(run, "gymnasium_eval.json"))
        assert np.asarray(g["gymnasium_returns"]).shape == (2, 2)
        np.testing.assert_allclose(np.asarray(g["mjx_returns"])[:, 0], final)  # the same policies
        assert f"| {label} | {report.ret(g['mjx_mean'])} ± {report.ret(g['mjx_std'])} |" in text
        assert os.path.getsize(os.path.join(run, "videos", "mosaic.mp4")) > 1000
    assert "SAC (sac_halfcheetah) > ppo (ppo_halfcheetah)" in text
    assert os.path.exists(os.path.join(d, "curves_halfcheetah.png"))
    record = json.load(open(os.path.join(d, "study.json")))
    assert record["plan"]["study"] == "quick" and record["wall_seconds"] > 0


PROBES = """
seeds: 2
episodes: 2
runs:
  ppo_probe: [algo=ppo, env=pointmass, total_steps=24000, algo.num_envs=4, algo.rollout_steps=100, algo.num_minibatches=4, algo.num_epochs=2, chunk_iterations=3]
  sac_probe: [algo=sac, env=pointmass, total_steps=6000, algo.warmup_steps=1000, "algo.actor_hidden=[16,16]", "algo.critic_hidden=[16,16]", chunk_iterations=1]
"""


@pytest.mark.xdist_group("study_devices")
def test_a_study_runs_one_per_device_stops_and_resumes_without_recomputing(tmp_path):
    spec = tmp_path / "probes.yaml"
    spec.write_text(PROBES)
    devices = {"XLA_FLAGS": "--xla_force_host_platform_device_count=2"}
    args = [f"study={spec}", f"out_dir={tmp_path / 'studies'}", "algo.learning_rate=1e-3"]
    log_path = tmp_path / "log"
    with open(log_path, "w") as log:
        proc = study(args, tmp_path, devices, wait=False, log=log)
        deadline = time.time() + 600
        while time.time() < deadline and proc.poll() is None:
            if re.search(r"\[ppo_probe\] \[#+ *\] iter", open(log_path).read()):
                break
            time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=600) == 0
    text = open(log_path).read()
    assert "2 at a time on 2 x cpu" in text and "Traceback" not in text, text[-3000:]
    d = only_study_dir(tmp_path / "studies")
    assert "resume=" in text and not os.path.exists(os.path.join(d, "report.md"))
    done_before = {
        r: os.path.getmtime(os.path.join(d, r, "summary.json"))
        for r in ("ppo_probe", "sac_probe")
        if os.path.exists(os.path.join(d, r, "summary.json"))
        and results.read_summary(os.path.join(d, r))["complete"]
    }
    out = study([f"resume={d}"], tmp_path, devices)
    assert out.returncode == 0, out.stderr[-3000:]
    for r, mtime in done_before.items():  # finished runs kept, not recomputed
        assert os.path.getmtime(os.path.join(d, r, "summary.json")) == mtime
    for r in ("ppo_probe", "sac_probe"):
        s = results.read_summary(os.path.join(d, r))
        assert s["complete"] and s["device"]["seed_devices"] == 1  # one run per device
    assert os.path.exists(os.path.join(d, "report.md"))
    record = json.load(open(os.path.join(d, "study.json")))
    assert [x["resumed"] for x in record["sessions"]] == [False, True]
