"""The benchmark scripts' logic at --small size (their real sizes run on the GPU)."""

import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _run(args, tmp_path):
    env = {**os.environ, "JAX_PLATFORMS": "cpu"}
    out = subprocess.run(
        [sys.executable, *args],
        cwd=str(tmp_path),
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    return out


def test_physics_small(tmp_path):
    path = tmp_path / "physics.json"
    out = _run(
        [os.path.join(ROOT, "benchmarks", "physics.py"), "--small", "--out", str(path)], tmp_path
    )
    record = json.loads(path.read_text())
    assert record["device"] and record["jax_version"] and record["command"].startswith("python")
    rows = record["results"]
    assert [r["batch"] for r in rows] == [1, 2]
    assert all(r["env_steps_per_s"] > 0 and r["compile_s"] > 0 for r in rows)
    assert "| env | model | batch |" in out.stdout


def test_grid_small(tmp_path):
    path = tmp_path / "grid.json"
    _run(
        [
            os.path.join(ROOT, "benchmarks", "grid.py"),
            "--small",
            "--work",
            str(tmp_path / "w"),
            "--out",
            str(path),
        ],
        tmp_path,
    )
    record = json.loads(path.read_text())
    assert [r["label"] for r in record["runs"]] == ["probe_ppo", "probe_sac"]
    for r in record["runs"]:
        assert r["returncode"] == 0 and r["summary"]["complete"], r
