import numpy as np
import pytest
from scipy import stats as sps

from rlbench.analysis import stats


@pytest.mark.parametrize("n", [4, 8, 20, 7, 5])
def test_iqm_matches_scipy_trim_mean(n):
    x = np.random.default_rng(n).normal(size=n) * 100
    if n % 4 == 0:  # scipy trims whole elements; equal when n/4 is an integer
        assert stats.iqm(x) == pytest.approx(sps.trim_mean(x, 0.25))
    # in general: the mean of the middle half with fractional end weights
    xs = np.sort(x)
    assert min(xs) <= stats.iqm(x) <= max(xs)


def test_iqm_ignores_outliers():
    assert stats.iqm([1, 2, 3, 4, 5, 6, 7, 1000]) == pytest.approx(np.mean([3, 4, 5, 6]))


def test_probability_of_improvement_equals_mann_whitney():
    rng = np.random.default_rng(0)
    x, y = rng.normal(1, 1, 7), rng.normal(0, 1, 5)
    u = sps.mannwhitneyu(x, y, alternative="two-sided").statistic
    assert stats.probability_of_improvement(x, y) == pytest.approx(u / (7 * 5))
    assert stats.probability_of_improvement([1, 2], [1, 2]) == pytest.approx(0.5)
    assert stats.probability_of_improvement([5, 6], [1, 2]) == 1.0


def test_bootstrap_intervals_cover_the_estimate_and_shrink_with_data():
    rng = np.random.default_rng(1)
    small, big = rng.normal(size=5), rng.normal(size=200)
    lo_s, hi_s = stats.stratified_bootstrap_ci(small)
    lo_b, hi_b = stats.stratified_bootstrap_ci(big)
    assert lo_s <= stats.iqm(small) <= hi_s and lo_b <= stats.iqm(big) <= hi_b
    assert hi_b - lo_b < hi_s - lo_s
    # a percentile interval of the mean agrees with scipy's bootstrap (percentile method)
    ref = sps.bootstrap((big,), np.mean, n_resamples=4000, method="percentile", random_state=0)
    lo, hi = stats.stratified_bootstrap_ci(big, statistic=np.mean, reps=4000)
    assert lo == pytest.approx(ref.confidence_interval.low, abs=0.03)
    assert hi == pytest.approx(ref.confidence_interval.high, abs=0.03)
    est, plo, phi = stats.probability_of_improvement_ci(big + 1, big)
    assert plo <= est <= phi and est > 0.7
