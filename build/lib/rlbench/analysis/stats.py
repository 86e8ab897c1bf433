"""Statistics over seeds, following Agarwal et al. (2021, "Deep RL at the edge of the statistical
precipice", the method of the rliable library): interquartile mean with a stratified bootstrap
confidence interval, and the probability of improvement P(X > Y) with its interval.

Scores are arrays [runs] for one task, or [runs, tasks] for several (tasks are the strata)."""

from __future__ import annotations

import numpy as np


def iqm(scores: np.ndarray) -> float:
    """Interquartile mean: the mean of the middle 50% of all scores (25% trimmed each side)."""
    x = np.sort(np.asarray(scores, dtype=np.float64).ravel())
    n = x.size
    lo, hi = n / 4.0, 3.0 * n / 4.0
    # fractional weights at the cut points, as scipy.stats.trim_mean does for integer cuts
    idx = np.arange(n)
    w = np.clip(np.minimum(idx + 1 - lo, hi - idx), 0.0, 1.0)
    return float(np.sum(w * x) / np.sum(w))


def stratified_bootstrap_ci(
    scores: np.ndarray, statistic=iqm, reps: int = 2000, alpha: float = 0.05, seed: int = 0
) -> tuple[float, float]:
    """Percentile interval of ``statistic`` under resampling runs with replacement within each task.

    scores: [runs] or [runs, tasks].
    """
    x = np.asarray(scores, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None]
    rng = np.random.default_rng(seed)
    runs, tasks = x.shape
    stats = np.empty(reps)
    for r in range(reps):
        idx = rng.integers(0, runs, size=(runs, tasks))
        stats[r] = statistic(np.take_along_axis(x, idx, axis=0))
    return float(np.quantile(stats, alpha / 2)), float(np.quantile(stats, 1 - alpha / 2))


def probability_of_improvement(x: np.ndarray, y: np.ndarray) -> float:
    """P(X > Y) + 0.5 P(X = Y) for one draw of each: the Mann-Whitney U statistic / (n m)."""
    x = np.asarray(x, dtype=np.float64).ravel()
    y = np.asarray(y, dtype=np.float64).ravel()
    greater = (x[:, None] > y[None, :]).mean()
    ties = (x[:, None] == y[None, :]).mean()
    return float(greater + 0.5 * ties)


def probability_of_improvement_ci(
    x: np.ndarray, y: np.ndarray, reps: int = 2000, alpha: float = 0.05, seed: int = 0
) -> tuple[float, float, float]:
    """(estimate, low, high): P(X > Y) with a bootstrap interval resampling each side's runs."""
    x = np.asarray(x, dtype=np.float64).ravel()
    y = np.asarray(y, dtype=np.float64).ravel()
    rng = np.random.default_rng(seed)
    stats = np.empty(reps)
    for r in range(reps):
        stats[r] = probability_of_improvement(
            x[rng.integers(0, x.size, x.size)], y[rng.integers(0, y.size, y.size)]
        )
    return (
        probability_of_improvement(x, y),
        float(np.quantile(stats, alpha / 2)),
        float(np.quantile(stats, 1 - alpha / 2)),
    )
