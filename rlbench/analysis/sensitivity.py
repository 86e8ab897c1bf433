"""Swept runs in a report (``rlbench.training.trials``): each combination of swept values as a run of its
own seeds, and the sensitivity figure, final return against each swept value with a 95%
bootstrap interval of the mean over seeds.

A report's run is a dict (``rlbench.reporting.report.load``): ``dir``, ``summary``, ``metrics`` (leaves
[seed, iteration]), ``final`` [seed] and ``gymnasium`` (the check's record or None). A view of a
swept run keeps those keys for its own seeds, with ``label`` (its name in the report),
``values`` (its swept values) and ``trials`` (its rows in the run's files).
"""

from __future__ import annotations

import os

import numpy as np

from rlbench.analysis import stats
from rlbench.storage import results
from rlbench.storage.results import write_png

# the Gymnasium check's per-seed lists a view keeps for its own seeds
PER_SEED = (
    "mjx_returns",
    "gymnasium_returns",
    "gymnasium_lengths",
    "mjx_mean_per_seed",
    "gymnasium_mean_per_seed",
    "gymnasium_std_per_seed",
    "relative_gap_per_seed",
    "gap_is_absolute_per_seed",
    "within_tolerance_per_seed",
)


def value_text(values: dict) -> str:
    """{"algo.learning_rate": 0.0003} -> "learning_rate=0.0003"."""
    return ",".join(f"{k.removeprefix('algo.')}={v:g}" for k, v in values.items())


def views(run: dict) -> list[dict]:
    """A swept run as one run per combination of its values (a plain run: itself)."""
    s = run["summary"]
    sweep = s.get("sweep")
    if not sweep:
        return [run]
    seeds, base = s["seeds"], os.path.basename(os.path.normpath(run["dir"]))
    out = []
    for v, (row, own) in enumerate(
        zip(sweep["per_value"], results.per_value_seeds(s), strict=True)
    ):
        rows = slice(v * seeds, (v + 1) * seeds)
        summary = {
            **s,
            **own,
            # the program's wall-clock and rate are shared by all its trials
            "run_seconds": s["run_seconds"] / len(sweep["per_value"]),
            "compile_seconds": s["compile_seconds"] / len(sweep["per_value"]),
        }
        gym = run.get("gymnasium")
        if gym is not None:
            gym = {**gym, **{k: gym[k][rows] for k in PER_SEED if k in gym}}
            g = np.asarray(gym["gymnasium_mean_per_seed"], float)
            m = np.asarray(gym["mjx_mean_per_seed"], float)
            gym.update(mjx_mean=m.mean(), mjx_std=m.std(), gymnasium_mean=g.mean())
            gym["gymnasium_std"] = g.std()
        out.append(
            {
                **run,
                "summary": summary,
                "metrics": {k: np.asarray(x)[rows] for k, x in run["metrics"].items()},
                "final": np.asarray(run["final"])[rows],
                "gymnasium": gym,
                "label": f"{base}[{value_text(row['values'])}]",
                "values": row["values"],
                "trials": list(range(rows.start, rows.stop)),
            }
        )
    return out


def interval(finals: np.ndarray) -> tuple[float, float, float]:
    """(mean, low, high): the mean over seeds and its 95% bootstrap interval (NaN: no seed)."""
    f = np.asarray(finals, float)
    f = f[np.isfinite(f)]
    if not f.size:
        return (np.nan, np.nan, np.nan)
    lo, hi = stats.stratified_bootstrap_ci(f, statistic=np.mean)
    return float(f.mean()), lo, hi


def draw(views_of_run: list[dict], path: str) -> str:
    """The sensitivity figure of one swept run: final return against the first swept field's
    values (a log axis where they span a factor of 10 or more), one line per combination of the
    other fields, mean over seeds with its 95% interval."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    first = next(iter(views_of_run[0]["values"]))
    lines: dict[str, list] = {}
    for v in views_of_run:
        rest = {k: x for k, x in v["values"].items() if k != first}
        lines.setdefault(value_text(rest), []).append((v["values"][first], *interval(v["final"])))
    fig, ax = plt.subplots(figsize=(6, 4))
    for label, pts in lines.items():
        x, mean, lo, hi = (np.asarray(c, float) for c in zip(*sorted(pts), strict=True))
        ax.errorbar(
            x, mean, yerr=[mean - lo, hi - mean], marker="o", capsize=4, label=label or None
        )
    xs = [v["values"][first] for v in views_of_run]
    if min(xs) > 0 and max(xs) / min(xs) >= 10:
        ax.set_xscale("log")
    s = views_of_run[0]["summary"]
    ax.set_xlabel(first)
    ax.set_ylabel("final return (mean over seeds, 95% CI)")
    ax.set_title(f"{s['algo']} on {s['env']}: {s['seeds']} seeds per value")
    if any(lines):
        ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    write_png(path, fig, dpi=110)
    plt.close(fig)
    return path


def section(runs: list[dict], out_dir: str, fmt=lambda x: f"{x:,.0f}") -> str:
    """The report's sensitivity section: per swept run, its figure and a row per value;
    ``fmt`` writes a return."""
    by_dir: dict[str, list] = {}
    for r in runs:
        if "values" in r:
            by_dir.setdefault(r["dir"], []).append(r)
    if not by_dir:
        return "No swept run (`sweep.algo.FIELD=[...]`)."
    from rlbench.analysis.curves import name

    parts = []
    for d, vs in by_dir.items():
        base = os.path.basename(os.path.normpath(d))
        fig = draw(vs, os.path.join(out_dir, f"sensitivity_{base}.png"))
        parts += [
            f"![sensitivity of {base}]({os.path.basename(fig)})",
            "",
            "| run | values | seeds | final return: mean [95% CI] | worst | best |",
            "|---|---|---:|---:|---:|---:|",
        ]
        for v in vs:
            mean, lo, hi = interval(v["final"])
            f = np.asarray(v["final"], float)
            f = f[np.isfinite(f)]
            worst, best = (fmt(f.min()), fmt(f.max())) if f.size else ("", "")
            parts.append(
                f"| {name(v)} | {value_text(v['values'])} | {f.size}/{len(v['final'])} | "
                f"{fmt(mean)} [{fmt(lo)}, {fmt(hi)}] | {worst} | {best} |"
            )
        parts.append("")
    return "\n".join(parts)
