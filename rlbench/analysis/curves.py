"""Training curves of saved runs, one figure per environment: returns against training
episodes, env steps and wall-clock, mean ± std over seeds with each seed a thin line, every run
overlaid (the study's Figures 1-4)."""

from __future__ import annotations

import os
from collections import defaultdict

import numpy as np

from rlbench.storage import results


def name(run: dict) -> str:
    """A run's name in a report: its directory's base name (two runs of one algorithm on one
    environment are told apart by it), or a swept run's view's label (``sensitivity.views``)."""
    return run.get("label") or os.path.basename(os.path.normpath(run["dir"]))


def _band(ax, x, y, label):
    """Mean ± std over seeds of y [seeds, iterations] against x [iterations], and each seed thin.
    Iterations without a value (no episode ended, no evaluation ran: NaN) are left out rather
    than drawn as gaps, so sparse series (many environments per seed end their episodes together,
    evaluations run every k-th iteration) are still lines."""
    import warnings

    x, y = np.asarray(x, float), np.asarray(y, float)
    some = ~np.all(np.isnan(y), 0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        mean, std = np.nanmean(y[:, some], 0), np.nanstd(y[:, some], 0)
    (line,) = ax.plot(x[some], mean, label=label, lw=2, marker="." if some.sum() < 30 else None)
    ax.fill_between(x[some], mean - std, mean + std, color=line.get_color(), alpha=0.2)
    for row in y:
        has = ~np.isnan(row)
        ax.plot(x[has], row[has], color=line.get_color(), lw=0.5, alpha=0.5)


# rows of the curves figure: metric, y label
CURVES = (
    ("return_mean", "training episode return"),
    ("eval_return", "evaluation return (deterministic)"),
)


def curves(runs: list[dict], out_dir: str) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import EngFormatter

    by_env = defaultdict(list)
    for r in runs:
        by_env[r["summary"]["env"]].append(r)
    paths = []
    for env, rs in sorted(by_env.items()):
        fig, grid = plt.subplots(len(CURVES), 3, figsize=(15, 4 * len(CURVES)), squeeze=False)
        for axes, (key, ylabel) in zip(grid, CURVES, strict=True):
            for r in rs:
                m = r["metrics"]
                if key not in m:
                    continue
                y = m[key]
                label = f"{name(r)}: {r['summary']['algo']} ({r['summary']['seeds']} seeds)"
                _band(axes[0], np.nanmean(m["episodes"], 0), y, label)
                _band(axes[1], m["env_steps"][0], y, label)
                if "wall_seconds" in m:
                    _band(axes[2], m["wall_seconds"][0], y, label)
            for ax, xl in zip(
                axes, ["training episodes", "env steps per seed", "wall-clock s"], strict=True
            ):
                ax.set_xlabel(xl)
                ax.set_ylabel(ylabel)
                ax.grid(alpha=0.3)
            # 100k, 1M: plain integers run into each other past 100,000 steps
            axes[1].xaxis.set_major_formatter(EngFormatter(sep=""))
        # one legend under the grid: inside an axis it covered the curves once three runs shared it
        legend = {}  # label -> handle, over every axis: a run may lack one row's metric
        for ax in grid[:, 1]:
            for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
                legend.setdefault(label, handle)
        handles, labels = list(legend.values()), list(legend)
        columns = min(len(labels), 2) or 1
        rows = -(-len(labels) // columns)
        fig.legend(handles, labels, loc="lower center", ncol=columns, frameon=False)
        bottom = (0.3 * rows + 0.15) / fig.get_figheight()
        fig.suptitle(f"{env}: mean ± std over seeds, thin lines are seeds")
        fig.tight_layout(rect=(0, bottom, 1, 1))
        path = os.path.join(out_dir, f"curves_{env}.png")
        results.write_png(path, fig, dpi=90)
        plt.close(fig)
        paths.append(path)
    return paths
