"""The report's tables of saved runs (each a function of the loaded runs, ``report.load``): the
final returns with IQM and intervals, P(X > Y), the compute cost beside the seed study's, and
the Gymnasium check with the spread of its episodes."""

from __future__ import annotations

import numpy as np

from rlbench.analysis import stats
from rlbench.analysis.curves import name
from rlbench.analysis.format import finite, ret
from rlbench.storage import results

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
# Its trials per configuration: 5 of PPO on each environment, 3 of SAC on Hopper, 1 on
# HalfCheetah; with STUDY_MINUTES, 14 hours of trials in all.
STUDY_TRIALS = {
    ("ppo", "hopper"): 5,
    ("ppo", "halfcheetah"): 5,
    ("sac", "hopper"): 3,
    ("sac", "halfcheetah"): 1,
}
SEED_STUDY_HOURS = sum(STUDY_MINUTES[k] * n for k, n in STUDY_TRIALS.items()) / 60


def table(runs: list[dict]) -> str:
    lines = [
        "| run | algo | env | seeds | final return | IQM [95% CI] | worst | best | episodes/seed | "
        "env steps/seed | wall-clock total s | per seed s | env steps/s | device |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in runs:
        s, f = r["summary"], finite(r["final"])
        wall = s["run_seconds"] + s["compile_seconds"]
        if not f.size:
            lines.append(
                f"| {name(r)} | {s['algo']} | {s['env']} | {s['seeds']} | {results.no_return(s)} "
                f"| | | | | {s['env_steps_per_seed']:,} | {wall:.0f} | | | "
                f"{s['device']['device_kind']} |"
            )
            continue
        lo, hi = stats.stratified_bootstrap_ci(f)
        diverged = len(s.get("diverged_seeds") or [])
        seeds = f"{s['seeds']}" + (f" ({diverged} diverged)" if diverged else "")
        lines.append(
            f"| {name(r)} | {s['algo']} | {s['env']} | {seeds} | {ret(f.mean())} ± {ret(f.std())} | "
            f"{ret(stats.iqm(f))} [{ret(lo)}, {ret(hi)}] | {ret(f.min())} | {ret(f.max())} | "
            f"{np.mean(s['episodes_per_seed']):.0f} | {s['env_steps_per_seed']:,} | {wall:.0f} | "
            f"{wall / s['seeds']:.0f} | {s['env_steps_per_second']:,.0f} | "
            f"{s['device']['device_kind']} |"
        )
    return "\n".join(lines)


def sac_vs_ppo(runs: list[dict]) -> str:
    """P(X > Y) for every pair of runs of two algorithms on one environment, X the one registered
    later (SAC against both PPO variants, base PPO against PPO, an algorithm of one's own against
    all three), each run named (a dict keyed by algorithm and environment once kept only the
    last PPO run)."""
    from rlbench.config import algorithms

    order = {name: i for i, name in enumerate(algorithms())}
    label = lambda algo: algorithms()[algo].label if algo in order else algo
    lines = ["| env | comparison | P(X > Y) [95% CI] |", "|---|---|---:|"]
    for x in runs:
        ax, env = x["summary"]["algo"], x["summary"]["env"]
        for y in runs:
            ay = y["summary"]["algo"]
            if y["summary"]["env"] != env or order.get(ay, -1) >= order.get(ax, -1):
                continue
            fx, fy = finite(x["final"]), finite(y["final"])
            if not (fx.size and fy.size):
                continue
            p, lo, hi = stats.probability_of_improvement_ci(fx, fy)
            lines.append(
                f"| {env} | {label(ax)} ({name(x)}) > {label(ay)} ({name(y)}) | "
                f"{p:.2f} [{lo:.2f}, {hi:.2f}] |"
            )
    return "\n".join(lines) if len(lines) > 2 else "No environment has runs of two algorithms."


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


FAILED_FRACTION = 0.5  # an evaluation episode below this fraction of its seed's median failed


def episode_spread(returns: np.ndarray) -> dict:
    """Evaluation episodes [S, E] of a run: their quantiles over every episode, and the share
    of failed episodes (below FAILED_FRACTION of their own seed's median: a policy that usually
    runs and sometimes falls, not a seed that is weak throughout)."""
    r = np.asarray(returns, float)
    median = np.median(r, axis=1, keepdims=True)
    # a seed whose median is not positive has no healthy episodes to fall short of
    failed = r < np.where(median > 0, FAILED_FRACTION * median, -np.inf)
    q = np.percentile(r, [0, 10, 50, 90, 100])
    return {"quantiles": q.tolist(), "failed_share": float(failed.mean()), "episodes": r.size}


def gymnasium_section(runs: list[dict]) -> str:
    """Per run: the same final policies in Gymnasium beside MJX, seeds within tolerance, and the
    spread of the Gymnasium episodes (where ``rlbench.evaluate --gymnasium`` has run)."""
    from rlbench.evaluation.gymnasium import gap_text

    lines = [
        "| run | MJX | Gymnasium | seeds within tolerance | largest gap | episodes: min / p10 / "
        "median / p90 / max | failed episodes |",
        "|---|---:|---:|---:|---|---|---:|",
    ]
    for r in runs:
        g = r["gymnasium"]
        if g is None:
            lines.append(
                f"| {name(r)} | not checked (`python -m rlbench.evaluate RUN --gymnasium`) | | | | | |"
            )
            continue
        within = g["within_tolerance_per_seed"]
        worst = int(np.argmax(g["relative_gap_per_seed"]))
        spread = episode_spread(g["gymnasium_returns"])
        q = " / ".join(ret(x) for x in spread["quantiles"])
        lines.append(
            f"| {name(r)} | {ret(g['mjx_mean'])} ± {ret(g['mjx_std'])} | "
            f"{ret(g['gymnasium_mean'])} ± {ret(g['gymnasium_std'])} | {sum(within)}/{len(within)} "
            f"| seed {worst}: {gap_text(g, worst)} | {q} | "
            f"{100 * spread['failed_share']:.0f}% of {spread['episodes']} |"
        )
    return "\n".join(lines)
