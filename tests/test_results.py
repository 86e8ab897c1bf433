import numpy as np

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


def test_csv_round_trip_and_atomic_write(tmp_path):
    m = {"a": np.arange(6.0).reshape(2, 3), "b": np.full((2, 3), np.nan)}
    results.atomic_write(str(tmp_path / "metrics.csv"), results.metrics_csv(m))
    back = results.read_metrics(str(tmp_path))
    np.testing.assert_array_equal(back["a"], m["a"])
    assert np.isnan(back["b"]).all()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".tmp-")]


def test_git_revision_prefers_the_environment(monkeypatch):
    from rlbench.run import _git_revision

    _git_revision.cache_clear()
    monkeypatch.setenv("RLBENCH_GIT_REVISION", "abc1234")
    assert _git_revision() == "abc1234"
    monkeypatch.delenv("RLBENCH_GIT_REVISION")
    assert _git_revision() == "abc1234"  # fixed at the first call: the code the run imported
    _git_revision.cache_clear()
    assert _git_revision() not in ("", "abc1234")
    _git_revision.cache_clear()
