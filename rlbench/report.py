"""The comparison report: ``python -m rlbench.report RUN_DIR... [--out DIR]``.

Reads saved runs only. Writes ``report.md`` with PNG figures beside it: training and evaluation
returns over seeds (against episodes, env steps and wall-clock), a table per algorithm and
environment (final return, IQM with a 95% stratified-bootstrap interval, worst and best seed,
cost), the probability that SAC beats PPO on each environment, the compute cost next to the
study's, and gait labels from rollouts of each seed's final policy (where a run has a checkpoint
and a MuJoCo task).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
from collections import defaultdict

import numpy as np

from rlbench import results
from rlbench.analysis import gaits, stats

STUDY_STEPS = 1_000_000  # the study's 1000 episodes at HalfCheetah's fixed 1000 steps
# The study's wall-clock per trial (minutes), from its text.
STUDY_MINUTES = {
    ("ppo", "hopper"): 30,
    ("ppo", "halfcheetah"): 30,
    ("ppo_base", "hopper"): 30,
    ("ppo_base", "halfcheetah"): 30,
    ("sac", "hopper"): 60,
    ("sac", "halfcheetah"): 360,
}


def load(run_dirs: list[str]) -> list[dict]:
    runs = []
    for d in run_dirs:
        s = results.read_summary(d)
        m = results.read_metrics(d)
        runs.append({"dir": d, "summary": s, "metrics": m, "final": results.final_returns(m)})
    return runs


def name(run: dict) -> str:
    """A run's name in the report: its directory's base name (two runs of one algorithm on one
    environment are told apart by it)."""
    return os.path.basename(os.path.normpath(run["dir"]))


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
        fig.savefig(path, dpi=90)
        plt.close(fig)
        paths.append(path)
    return paths


def table(runs: list[dict]) -> str:
    lines = [
        "| run | algo | env | seeds | final return | IQM [95% CI] | worst | best | episodes/seed | "
        "env steps/seed | wall-clock total s | per seed s | env steps/s | device |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in runs:
        s, f = r["summary"], r["final"]
        f = f[np.isfinite(f)]
        lo, hi = stats.stratified_bootstrap_ci(f) if f.size else (np.nan, np.nan)
        wall = s["run_seconds"] + s["compile_seconds"]
        lines.append(
            f"| {name(r)} | {s['algo']} | {s['env']} | {s['seeds']} | {f.mean():.0f} ± {f.std():.0f} | "
            f"{stats.iqm(f):.0f} [{lo:.0f}, {hi:.0f}] | {f.min():.0f} | {f.max():.0f} | "
            f"{np.mean(s['episodes_per_seed']):.0f} | {s['env_steps_per_seed']:,} | {wall:.0f} | "
            f"{wall / s['seeds']:.0f} | {s['env_steps_per_second']:,.0f} | "
            f"{s['device']['device_kind']} |"
        )
    return "\n".join(lines)


def sac_vs_ppo(runs: list[dict]) -> str:
    """P(SAC > PPO) for every SAC run against every PPO run of either variant on its environment,
    each named (a dict keyed by algorithm and environment once kept only the last PPO run)."""
    lines = ["| env | comparison | P(X > Y) [95% CI] |", "|---|---|---:|"]
    for x in runs:
        if x["summary"]["algo"] != "sac":
            continue
        env = x["summary"]["env"]
        for y in runs:
            if y["summary"]["algo"] in ("ppo", "ppo_base") and y["summary"]["env"] == env:
                p, lo, hi = stats.probability_of_improvement_ci(x["final"], y["final"])
                lines.append(
                    f"| {env} | SAC ({name(x)}) > {y['summary']['algo']} ({name(y)}) | "
                    f"{p:.2f} [{lo:.2f}, {hi:.2f}] |"
                )
    return "\n".join(lines) if len(lines) > 2 else "No environment has both SAC and PPO runs."


def cost(runs: list[dict]) -> str:
    lines = [
        "| run | algo | env | measured s per trial (all seeds in one program) | "
        "study min per trial | study / measured |",
        "|---|---|---|---:|---:|---:|",
    ]
    for r in runs:
        s = r["summary"]
        per_trial = (s["run_seconds"] + s["compile_seconds"]) / s["seeds"]
        study = STUDY_MINUTES.get((s["algo"], s["env"]))
        # only a trial as long as the study's (1000 episodes; 1M steps on HalfCheetah) compares;
        # PPO's 2048-step rollouts make 488 iterations = 999,424 steps, 99.94% of it
        if not study:
            ratio = "n/a"
        elif s["env_steps_per_seed"] < 0.99 * STUDY_STEPS:
            ratio = "n/a (shorter than the study's trials)"
        else:
            ratio = f"{study * 60 / per_trial:,.1f}x"
        lines.append(
            f"| {name(r)} | {s['algo']} | {s['env']} | {per_trial:,.1f} ({s['device']['device_kind']}, "
            f"{s['env_steps_per_seed']:,} steps) | {study or 'n/a'} | {ratio} |"
        )
    return "\n".join(lines)


def no_eval_note(runs: list[dict]) -> str:
    """The sentence naming the runs with a seed whose final return is a training-episode mean,
    because it stopped before its first deterministic evaluation ("" where every seed has one)."""
    missing = [name(r) for r in runs if not results.evaluated(r["metrics"]).all()]
    if not missing:
        return ""
    return (
        " No evaluation ran in " + ", ".join(missing) + ": their final return is the last "
        "training-episode mean."
    )


def gait_section(runs: list[dict], th: gaits.GaitThresholds) -> str:
    from rlbench.evaluate import rollouts

    lines = []
    for r in runs:
        s = r["summary"]
        has_policy = os.path.isdir(os.path.join(r["dir"], "checkpoint")) or os.path.exists(
            os.path.join(r["dir"], "policy.msgpack")
        )
        if s["env"] not in ("hopper", "halfcheetah") or not has_policy:
            continue
        ro = rollouts(r["dir"])
        labels = []
        for i in range(ro["returns"].shape[0]):
            n = max(1, int(ro["lengths"][i]))
            traj = {k: ro[k][i, :n] for k in ("x_velocity", "torso_angle", "terminated")}
            if s["env"] == "hopper":
                labels.append(gaits.label_hopper(traj, ro["alive"].shape[1], th))
            else:
                labels.append(gaits.label_halfcheetah(traj, th))
        order = gaits.HOPPER_LABELS if s["env"] == "hopper" else gaits.CHEETAH_LABELS
        lines.append(
            f"- {name(r)} ({s['algo']} on {s['env']}): {gaits.count_labels(labels, order)}"
        )
    return "\n".join(lines) or "No run with a saved policy of a MuJoCo task."


def write_report(
    run_dirs: list[str],
    out_dir: str,
    with_gaits: bool = True,
    th: gaits.GaitThresholds | None = None,
) -> str:
    th = th or gaits.GaitThresholds()
    os.makedirs(out_dir, exist_ok=True)
    runs = load(run_dirs)
    figs = curves(runs, out_dir)
    parts = [
        "# rlbench report",
        "",
        "Runs: " + ", ".join(f"`{r['dir']}`" for r in runs),
        "",
        "## Training curves",
        "",
        *[f"![{os.path.basename(p)}]({os.path.basename(p)})" for p in figs],
        "",
        "## Final returns",
        "",
        "Final return: each seed's last deterministic evaluation. IQM: interquartile mean over "
        "seeds with a 95% stratified-bootstrap interval (Agarwal et al. 2021)."
        + no_eval_note(runs),
        "",
        table(runs),
        "",
        "## Does SAC beat PPO?",
        "",
        sac_vs_ppo(runs),
        "",
        "## Compute cost",
        "",
        "The study ran one trial at a time on a CPU: PPO 30 min per trial, SAC 1 h (Hopper) and "
        "6 h (HalfCheetah). Here every seed of a configuration runs in one program, so the cost "
        "per trial is the run's wall-clock (compile included) divided by its seeds.",
        "",
        cost(runs),
        "",
        "## Gaits",
        "",
        f"Labels from one deterministic episode per seed (thresholds: {th}).",
        "",
        gait_section(runs, th) if with_gaits else "Not computed (--no-gaits).",
        "",
    ]
    path = os.path.join(out_dir, "report.md")
    results.atomic_write(path, "\n".join(parts))
    return path


def main(argv=None):
    p = argparse.ArgumentParser(description="Write report.md comparing saved runs.")
    p.add_argument("run_dirs", nargs="+")
    p.add_argument("--out", default="report", help="directory for report.md and its figures")
    p.add_argument("--no-gaits", action="store_true", help="skip the rollouts for gait labels")
    for f in dataclasses.fields(gaits.GaitThresholds):
        p.add_argument(
            f"--{f.name.replace('_', '-')}",
            type=type(f.default),
            default=f.default,
            help=f"gait threshold (default {f.default})",
        )
    args = p.parse_args(argv)
    th = gaits.GaitThresholds(
        **{f.name: getattr(args, f.name) for f in dataclasses.fields(gaits.GaitThresholds)}
    )
    print(write_report(args.run_dirs, args.out, not args.no_gaits, th))


if __name__ == "__main__":
    main()
