"""The whole study in one command: the quick study's report answers it from its run files; a
study of its own puts one run on each device, stops cleanly and resumes without recomputing."""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from rlbench.analysis.format import ret
from rlbench.storage import results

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


def check_quick_study(root, films: bool = True) -> None:
    """The quick study under ``root`` (README's main job, run by tests/test_install.py from the
    installed wheel): every section of its report, and its numbers against the run files; its
    videos where this machine renders (``films``), else the one line saying why there are none."""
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
    # report.html is written from the same sections, in the same order
    page = open(os.path.join(d, "report.html")).read()
    assert re.findall(r"<h2>(.*?)</h2>", page) == re.findall(r"^## (.+)$", text, re.M)
    # runs named relative to the report, so that its links work wherever the study is copied
    assert "Runs: [ppo_halfcheetah](ppo_halfcheetah/), [sac_halfcheetah](sac_halfcheetah/)" in text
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
        assert f"| {label} | {ret(g['mjx_mean'])} ± {ret(g['mjx_std'])} |" in text
        mosaic = os.path.join(run, "videos", "mosaic.mp4")
        assert os.path.getsize(mosaic) > 1000 if films else not os.path.exists(mosaic)
        # the check ran its command once, and that command played the episodes once
        check = open(os.path.join(d, "logs", f"{label}.check.log")).read()
        assert check.count("rlbench.evaluate ") == 1 and check.count("written: ") == 1, check
    assert "SAC (sac_halfcheetah) > PPO (GAE) (ppo_halfcheetah)" in text
    assert os.path.exists(os.path.join(d, "curves_halfcheetah.png"))
    record = json.load(open(os.path.join(d, "study.json")))
    assert record["plan"]["study"] == "quick" and record["wall_seconds"] > 0


HANGING_FFMPEG = """#!/bin/sh
touch "$(dirname "$0")/started"
exec sleep 600
"""


def _mtimes(d, names):
    return {n: os.path.getmtime(os.path.join(d, r, n)) for r in RUNS for n in names}


RUNS = ("ppo_halfcheetah", "sac_halfcheetah")


@pytest.mark.xdist_group("quick")  # the main job's quick study, run once (tests/conftest.py)
def test_a_study_that_cannot_render_finishes_and_a_stuck_video_stops_it(tmp_path, quick_study):
    """A copy of the quick study without its videos, resumed where nothing renders (GLFW
    without a display): it says once why its videos are skipped, writes its report and exits 0,
    within a time a hang would exceed. Resumed where rendering works but the encoder hangs (an
    ffmpeg that never returns), it stops within 10 s of SIGTERM, keeping everything; resumed
    again, it films both runs without training or checking anything again."""
    root, made = quick_study
    assert made.returncode == 0, made.stderr[-3000:]
    d = str(tmp_path / "s" / os.path.basename(only_study_dir(os.path.join(root, "studies"))))
    shutil.copytree(only_study_dir(os.path.join(root, "studies")), d)
    for r in RUNS:
        shutil.rmtree(os.path.join(d, r, "videos"), ignore_errors=True)
    sessions = len(json.load(open(os.path.join(d, "study.json")))["sessions"])
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.pop("RLBENCH_DEFAULT_MUJOCO_GL", None)
    env.pop("PYOPENGL_PLATFORM", None)
    env.update(JAX_PLATFORMS="cpu", PYTHONPATH=ROOT, MUJOCO_GL="glfw")
    cmd = [sys.executable, "-m", "rlbench.study", f"resume={d}"]
    out = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stderr.count("videos skipped") == 1 and "Traceback" not in out.stderr
    assert "GLFW" not in out.stderr.replace("MUJOCO_GL=glfw", ""), out.stderr[-3000:]
    assert os.path.exists(os.path.join(d, "report.md"))
    assert not any(os.path.exists(os.path.join(d, r, "videos", "mosaic.mp4")) for r in RUNS)
    kept = _mtimes(d, ("summary.json", "gymnasium_eval.json"))
    from tests.conftest import render_probe

    found = render_probe()
    if not found.get("backend"):  # the no-render path above holds; filming needs pixels
        pytest.skip(f"needs pixels: {found['reason']}")

    fake = tmp_path / "bin"
    fake.mkdir()
    (fake / "ffmpeg").write_text(HANGING_FFMPEG)
    (fake / "ffmpeg").chmod(0o755)
    del env["MUJOCO_GL"]  # rlbench chooses, as for a user
    stuck = {**env, "PATH": f"{fake}{os.pathsep}{env['PATH']}"}
    with open(tmp_path / "log", "w") as log:
        proc = subprocess.Popen(
            [sys.executable, "-m", "rlbench.study", f"resume={d}"],
            cwd=tmp_path,
            env=stuck,
            stdout=log,
            stderr=subprocess.STDOUT,
        )
        deadline = time.time() + 600
        while not (fake / "started").exists() and proc.poll() is None and time.time() < deadline:
            time.sleep(0.2)
        assert (fake / "started").exists(), open(tmp_path / "log").read()[-3000:]
        t0 = time.time()
        proc.send_signal(signal.SIGTERM)
        code = proc.wait(timeout=60)
        assert time.time() - t0 < 10
    text = open(tmp_path / "log").read()
    assert code == 0 and f"resume={d}" in text and "Traceback" not in text, text[-3000:]

    out = subprocess.run(
        [sys.executable, "-m", "rlbench.study", f"resume={d}"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert out.returncode == 0, out.stderr[-3000:]
    assert _mtimes(d, ("summary.json", "gymnasium_eval.json")) == kept  # nothing recomputed
    for r in RUNS:
        assert os.path.getsize(os.path.join(d, r, "videos", "mosaic.mp4")) > 1000
        assert os.path.exists(os.path.join(d, r, "videos", "mosaic.png"))
    record = json.load(open(os.path.join(d, "study.json")))
    assert [x["resumed"] for x in record["sessions"]][sessions:] == [True, True, True]
    last = record["sessions"][-1]
    assert last["jobs"]["ppo_halfcheetah/train"]["status"] == "done earlier"
    assert set(last["timeline"]) == set(RUNS) and "video" in last["timeline"]["ppo_halfcheetah"]
    assert os.path.exists(os.path.join(d, "timeline.png"))


def test_a_study_evaluates_robustness_where_its_file_or_command_line_asks(tmp_path):
    """robustness: true (paper, tuned, suite; or robustness=true) adds one robustness job per
    run of a MuJoCo body, after its training; the quick study leaves it out."""
    from rlbench.studies import plan as study_plan
    from rlbench.studies import steps as study_mod

    def jobs(own):
        plan = study_plan.make_plan(own, [])
        return plan, [j for j in study_mod.make_jobs(plan, study_plan.check(plan), str(tmp_path))]

    plan, quick = jobs({"study": "quick"})
    assert not plan.robustness and not [j for j in quick if j.name.endswith("/robustness")]
    plan, asked = jobs({"study": "quick", "robustness": "true"})
    rob = {j.name: j for j in asked if j.name.endswith("/robustness")}
    assert sorted(rob) == ["ppo_halfcheetah/robustness", "sac_halfcheetah/robustness"]
    assert rob["ppo_halfcheetah/robustness"].after == ("ppo_halfcheetah/train",)
    assert "rlbench.robustness" in rob["ppo_halfcheetah/robustness"].command
    assert study_plan.make_plan({"study": "paper"}, []).robustness
