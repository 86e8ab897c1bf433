import numpy as np
import pytest

from rlbench.storage import results


def test_diverged_seed_is_masked_from_its_step_on(tmp_path):
    m = {
        "env_steps": np.array([[1, 2, 3], [1, 2, 3]]),
        "return_mean": np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]),
        "eval_return": np.array([[np.nan, 2.5, np.nan], [np.nan, 5.5, np.nan]]),
        "diverged": np.array([[0, 0, 0], [0, 1, 1]]),
    }
    masked = results.mask_diverged(m)
    np.testing.assert_array_equal(masked["return_mean"][0], [1, 2, 3])
    assert masked["return_mean"][1, 0] == 4 and np.isnan(masked["return_mean"][1, 1:]).all()
    np.testing.assert_array_equal(masked["env_steps"], m["env_steps"])  # steps stay as reported
    final = results.final_returns(masked)
    assert final[0] == 2.5 and final[1] == 4.0  # seed 1: last value before it diverged


def _metrics():
    return {
        "env_steps": np.arange(6.0).reshape(2, 3),
        "eval_return": np.full((2, 3), np.nan),
        "diverged": np.zeros((2, 3)),
    }


def test_csv_round_trip_and_atomic_write_readable_by_all(tmp_path):
    import os
    import stat

    m = _metrics()
    results.atomic_write(str(tmp_path / "metrics.csv"), results.metrics_csv(m))
    back = results.read_metrics(str(tmp_path))
    np.testing.assert_array_equal(back["env_steps"], m["env_steps"])
    assert np.isnan(back["eval_return"]).all()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".tmp-")]
    umask = os.umask(0)
    os.umask(umask)
    mode = stat.S_IMODE(os.stat(tmp_path / "metrics.csv").st_mode)
    assert mode == 0o666 & ~umask  # not mkstemp's 0600


def test_compressed_metrics_read_the_same(tmp_path):
    import gzip

    m = _metrics()
    (tmp_path / "metrics.csv.gz").write_bytes(gzip.compress(results.metrics_csv(m).encode()))
    back = results.read_metrics(str(tmp_path))
    np.testing.assert_array_equal(back["env_steps"], m["env_steps"])


def test_summaries_are_valid_json_with_null_for_nan(tmp_path):
    import json

    results.write_json(str(tmp_path / "s.json"), {"mean": float("nan"), "per": [1.0, np.inf]})
    text = (tmp_path / "s.json").read_text()
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text) == {"mean": None, "per": [1.0, None]}


@pytest.mark.parametrize("content", [b"", b"{not json", b"[1, 2]", b'{"algo": "ppo"}'])
def test_damaged_summaries_are_refused_naming_the_file(tmp_path, content):
    (tmp_path / "summary.json").write_bytes(content)
    with pytest.raises(results.RunFileError, match=r"summary\.json: "):
        results.read_summary(str(tmp_path))


@pytest.mark.parametrize("content", [b"", b"seed,iteration\n", b"garbage\n1,2\n", b"\x1f\x8b\x08"])
def test_damaged_metrics_are_refused_naming_the_file(tmp_path, content):
    (tmp_path / "metrics.csv").write_bytes(content)
    with pytest.raises(results.RunFileError, match=r"metrics\.csv: "):
        results.read_metrics(str(tmp_path))


def test_git_revision_prefers_the_environment(monkeypatch):
    from rlbench.storage.provenance import git_revision as _git_revision

    _git_revision.cache_clear()
    monkeypatch.setenv("RLBENCH_GIT_REVISION", "abc1234")
    assert _git_revision() == "abc1234"
    monkeypatch.delenv("RLBENCH_GIT_REVISION")
    assert _git_revision() == "abc1234"  # fixed at the first call: the code the run imported
    _git_revision.cache_clear()
    assert _git_revision() not in ("", "abc1234")
    _git_revision.cache_clear()


def test_metrics_keep_every_float32_exactly_in_their_shortest_form(tmp_path):
    """A device metric (float32) is written in its shortest form, which reads back to the same
    float32; wall-clock seconds to the millisecond; xz and gz copies read the same."""
    import gzip
    import lzma

    rng = np.random.default_rng(0)
    m = _metrics()
    m["loss"] = rng.normal(size=(2, 3)).astype(np.float32).astype(np.float64)
    m["wall_seconds"] = np.array([[0.1234567, 1.0, 2.5], [3.0, 4.0, 5.0]])
    text = results.metrics_csv(m)
    assert text.splitlines()[1].endswith(",0.123") and len(text) < 400
    for name, pack in (("metrics.csv", bytes), ("metrics.csv.xz", lzma.compress)):
        d = tmp_path / name
        d.mkdir()
        (d / name).write_bytes(pack(text.encode()))
        back = results.read_metrics(str(d))
        np.testing.assert_array_equal(back["loss"].astype(np.float32), m["loss"].astype(np.float32))
        np.testing.assert_array_equal(back["loss"], m["loss"])
    gz = tmp_path / "gz"
    gz.mkdir()
    (gz / "metrics.csv.gz").write_bytes(gzip.compress(text.encode()))
    np.testing.assert_array_equal(results.read_metrics(str(gz))["loss"], m["loss"])


def test_the_committed_results_stay_within_their_limit_and_every_run_replays():
    """benchmarks/results/ as git tracks it holds at most LIMIT_BYTES, 20 MiB (a GPU call carries
    the whole checkout, 64 MiB at most, beside its wheels); no MP4s (a run keeps its mosaic
    still); every committed run keeps its policy file, or its sha256 where docs/results.md says
    why."""
    import os
    import subprocess
    import sys

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    sys.path.insert(0, root)
    from benchmarks.commit_run import LIMIT_BYTES

    listed = subprocess.run(
        ["git", "ls-files", "-z", "benchmarks/results"], cwd=root, capture_output=True, text=True
    ).stdout
    paths = [p for p in listed.split("\0") if p and os.path.exists(os.path.join(root, p))]
    if not paths:  # not a checkout: nothing to measure
        return
    assert sum(os.path.getsize(os.path.join(root, p)) for p in paths) <= LIMIT_BYTES
    assert not [p for p in paths if p.endswith(".mp4")]
    runs = {os.path.dirname(p) for p in paths if p.endswith("/summary.json")}
    for run in runs:
        kept = {os.path.basename(p) for p in paths if os.path.dirname(p) == run}
        assert kept & {"policy.msgpack", "policy.sha256"}, run


def test_a_run_is_copied_in_its_committed_form(tmp_path):
    """commit_run keeps the run's files but its checkpoint, TensorBoard files and MP4s, writes
    its metrics as .xz with the same values, and with --digest-only the policy's sha256."""
    import hashlib
    import os
    import sys

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    sys.path.insert(0, root)
    from benchmarks.commit_run import copy_run

    src = tmp_path / "run"
    for sub in ("checkpoint", "tb/seed_0", "videos"):
        (src / sub).mkdir(parents=True)
    m = _metrics()
    results.atomic_write(str(src / "metrics.csv"), results.metrics_csv(m))
    results.write_json(str(src / "summary.json"), {"algo": "ppo"})
    (src / "policy.msgpack").write_bytes(b"weights")
    (src / "videos" / "mosaic.mp4").write_bytes(b"mp4")
    (src / "videos" / "mosaic.png").write_bytes(b"png")
    (src / "checkpoint" / "state").write_bytes(b"big")
    got = copy_run(str(src), str(tmp_path / "kept"))
    assert got == ["metrics.csv.xz", "policy.msgpack", "summary.json", "videos/mosaic.png"]
    back = results.read_metrics(str(tmp_path / "kept"))
    np.testing.assert_array_equal(back["env_steps"], m["env_steps"])
    got = copy_run(str(src), str(tmp_path / "digest"), digest_only=True)
    assert "policy.sha256" in got and "policy.msgpack" not in got
    digest = (tmp_path / "digest" / "policy.sha256").read_text().split()[0]
    assert digest == hashlib.sha256(b"weights").hexdigest()


def test_a_run_without_a_return_says_whether_its_seeds_diverged_or_had_none_yet():
    """A run stopped before any training episode ended or any evaluation ran (a SAC warm-up)
    has no final return without having diverged; only seeds that all diverged are called so."""
    none_yet = {"final_return_per_seed": [None, None], "diverged_seeds": []}
    assert results.no_return(none_yet).startswith("no return yet")
    assert results.no_return({**none_yet, "diverged_seeds": [0, 1]}) == "every seed diverged"
    assert results.no_return({**none_yet, "diverged_seeds": [1]}).startswith("no return yet")
    assert results.no_return({"final_return_per_seed": [None, 3.0], "diverged_seeds": [0]}) is None
    # a summary written before diverged_seeds was recorded keeps the old words
    assert results.no_return({"final_return_per_seed": [None]}) == "every seed diverged"


def test_each_swept_value_without_a_return_says_why_from_its_own_seeds(capsys):
    """A swept run's values, 2 seeds each (trials 0-1, 2-3, 4-5): the first has returns, the
    second's seeds both diverged, the third's had none yet; the run's lines say so per value."""
    from rlbench.runtime.console import Console

    per_value = [
        {"values": {"algo.learning_rate": lr}, "final_returns": finals}
        for lr, finals in ((1e-3, [1.0, 3.0]), (1e-2, [None, None]), (1e-4, [None, None]))
    ]
    for row in per_value:
        ok = [x for x in row["final_returns"] if x is not None]
        row["final_return_mean"] = sum(ok) / len(ok) if ok else None
        row["final_return_std"] = 1.0 if ok else None
    summary = {
        "seeds": 2,
        "trials": 6,
        "final_return_per_seed": [1.0, 3.0, None, None, None, None],
        "final_return_mean": 2.0,
        "final_return_std": 1.0,
        "diverged_seeds": [2, 3],
        "env_steps_per_second": 10.0,
        "sweep": {"per_value": per_value},
    }
    why = results.no_return_per_value(summary)
    assert why[0] is None and why[1] == "every seed diverged" and why[2].startswith("no return yet")
    assert results.no_return_per_value({"seeds": 2, "final_return_per_seed": [1.0]}) == []
    Console(prefix="").finished(summary, {"compile_seconds": 1.0, "run_seconds": 2.0}, None, why)
    lines = capsys.readouterr().err.splitlines()
    assert lines[0] == "algo.learning_rate=0.001: final return 2.0 ± 1.0"
    assert lines[1] == "algo.learning_rate=0.01: every seed diverged"
    assert lines[2].startswith("algo.learning_rate=0.0001: no return yet")
    assert lines[3].startswith("final return 2.0 ± 1.0 over 6 trials")
