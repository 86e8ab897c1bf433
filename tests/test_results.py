import numpy as np
import pytest

from rlbench import results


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
    from rlbench.provenance import git_revision as _git_revision

    _git_revision.cache_clear()
    monkeypatch.setenv("RLBENCH_GIT_REVISION", "abc1234")
    assert _git_revision() == "abc1234"
    monkeypatch.delenv("RLBENCH_GIT_REVISION")
    assert _git_revision() == "abc1234"  # fixed at the first call: the code the run imported
    _git_revision.cache_clear()
    assert _git_revision() not in ("", "abc1234")
    _git_revision.cache_clear()
