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
import sys

import numpy as np

from rlbench import results, robustness
from rlbench.analysis import gaits, sensitivity, stats
from rlbench.analysis.curves import curves, name
from rlbench.envs import SUITE_ENVS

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


def draw_timeline(study: dict, out_dir: str) -> str | None:
    """timeline.png of a study's last session (``rlbench.analysis.timeline``)."""
    from rlbench.analysis import timeline

    sessions = study.get("sessions") or []
    if not sessions:
        return None
    last, plan = sessions[-1], study["plan"]
    title = (
        f"study={plan['study']}: {len(plan['runs'])} runs x {plan['seeds']} seeds, "
        f"{last.get('where') or last.get('device', '?')}"
    )
    return timeline.draw(last, SEED_STUDY_HOURS, title, os.path.join(out_dir, "timeline.png"))


def load(run_dirs: list[str]) -> list[dict]:
    """Each run's summary, metrics, final returns and Gymnasium check (None where not run);
    RunFileError naming a missing, empty or damaged file."""
    runs = []
    for d in run_dirs:
        s = results.read_summary(d)
        m = results.read_metrics(d)
        check = os.path.join(d, "gymnasium_eval.json")
        gym = results.read_json(check) if os.path.exists(check) else None
        final = results.final_returns(results.mask_diverged(m))
        run = {"dir": d, "summary": s, "metrics": m, "final": final, "gymnasium": gym}
        runs.extend(sensitivity.views(run))  # a swept run: one run per combination of values
    return runs


def ret(x: float) -> str:
    """A return as the tables print it: whole numbers, but one decimal where it is near zero
    (a quick run's -1.0 and -0.4 are not "-1" and "-0")."""
    x = float(x) + 0.0  # no negative zero
    return f"{x:,.1f}" if abs(x) < 100 else f"{x:,.0f}"


def _finite(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, float)
    return x[np.isfinite(x)]


def table(runs: list[dict]) -> str:
    lines = [
        "| run | algo | env | seeds | final return | IQM [95% CI] | worst | best | episodes/seed | "
        "env steps/seed | wall-clock total s | per seed s | env steps/s | device |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in runs:
        s, f = r["summary"], _finite(r["final"])
        wall = s["run_seconds"] + s["compile_seconds"]
        if not f.size:
            lines.append(
                f"| {name(r)} | {s['algo']} | {s['env']} | {s['seeds']} | every seed diverged "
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
            fx, fy = _finite(x["final"]), _finite(y["final"])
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


def gait_section(runs: list[dict], th: gaits.GaitThresholds, say=None) -> str:
    """Gait labels of each run's first evaluation episode per seed: the episodes its Gymnasium
    check played where it saved them (``rlbench.evaluate.EPISODES_FILE``), else MJX rollouts."""
    from rlbench.evaluate import EPISODES_FILE, load_run, read_episodes, rollouts

    lines = []
    for r in runs:
        s = r["summary"]
        has_policy = os.path.isdir(os.path.join(r["dir"], "checkpoint")) or os.path.exists(
            os.path.join(r["dir"], results.POLICY_FILE)
        )
        if s["env"] not in SUITE_ENVS or not has_policy:
            continue
        if not _finite(r["final"]).size:
            lines.append(f"- {name(r)}: every seed diverged; no policy to label")
            continue
        if say:
            say(f"gaits: one episode per seed of {name(r)}")
        if os.path.exists(os.path.join(r["dir"], EPISODES_FILE)):
            ro = read_episodes(r["dir"])
        else:
            ro = rollouts(load_run(r["dir"]))
        labels, order = [], ()
        for j, i in enumerate(r.get("trials") or range(ro["returns"].shape[0])):
            if not np.isfinite(r["final"][j]):
                continue  # a diverged seed's policy holds NaNs
            n = max(1, int(ro["lengths"][i]))
            traj = {k: ro[k][i, :n] for k in ("x_velocity", "torso_angle", "terminated")}
            one, order = gaits.label(s["env"], traj, ro["alive"].shape[1], th)
            labels.append(one)
        lines.append(
            f"- {name(r)} ({s['algo']} on {s['env']}): {gaits.count_labels(labels, order)}"
        )
    return "\n".join(lines) or "No run with a saved policy of a MuJoCo task."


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
    from rlbench.evaluate import gap_text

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


def study_section(study: dict) -> str:
    """What a study ran, with what command, on what, for how long (from its study.json)."""
    plan, sessions = study["plan"], study.get("sessions", [])
    seconds = sum(x["seconds"] for x in sessions)
    last = sessions[-1] if sessions else {}
    where = last.get("where") or f"{last.get('workers', 1)} run(s) at a time"
    return (
        f"Study `{plan['study']}`: {len(plan['runs'])} runs x {plan['seeds']} seeds, made with "
        f"`{study['command']}`; training, checks and videos took {seconds / 60:.1f} min on "
        f"{last.get('device', '?')}, {where}"
        + (f" over {len(sessions)} sessions (resumed)" if len(sessions) > 1 else "")
        + ". Each run's own command is in its summary.json."
    )


def run_links(run_dirs: list[str], out_dir: str) -> str:
    """Each run as a link relative to the report's own directory, so that the links work
    wherever the report and its runs are copied together."""
    rels = dict.fromkeys(os.path.relpath(d, out_dir) for d in run_dirs)
    return ", ".join(f"[{rel}]({rel}/)" for rel in rels)


@dataclasses.dataclass
class Section:
    """One part of the report: its heading (None for the part before the first heading), its
    Markdown blocks (paragraphs, tables, figure lines, lists: what rlbench itself writes), and
    a key the HTML page hangs its extras on (videos beside the gaits, links from the returns)."""

    title: str | None
    blocks: list[str]
    key: str = ""


def sections(
    runs: list[dict],
    out_dir: str,
    with_gaits: bool = True,
    th: gaits.GaitThresholds | None = None,
    say=None,
    study: dict | None = None,
) -> list[Section]:
    """The report, once, as a list of sections: report.md and report.html are both written
    from it (``markdown``, ``rlbench.report_html.page``). Draws the figures into ``out_dir``."""
    from rlbench.evaluate import NEAR_ZERO
    from rlbench.evaluate import TRANSFER_TOLERANCE as TOLERANCE

    th = th or gaits.GaitThresholds()
    if say:
        say(f"{len(runs)} runs read; drawing the curves")
    figs = curves(runs, out_dir)
    timeline_fig = draw_timeline(study, out_dir) if study else None
    preamble = [study_section(study)] if study else []
    if timeline_fig:
        preamble.append(f"![the study's timeline]({os.path.basename(timeline_fig)})")
    preamble.append("Runs: " + run_links([r["dir"] for r in runs], out_dir))
    return [
        Section(None, preamble, "preamble"),
        Section(
            "Training curves",
            ["\n".join(f"![{os.path.basename(p)}]({os.path.basename(p)})" for p in figs)],
        ),
        Section(
            "Final returns",
            [
                "Final return: each seed's last deterministic evaluation. IQM: interquartile mean "
                "over seeds with a 95% stratified-bootstrap interval (Agarwal et al. 2021)."
                + no_eval_note(runs),
                table(runs),
            ],
            "returns",
        ),
        Section("Sensitivity to swept hyperparameters", [sensitivity.section(runs, out_dir, ret)]),
        Section("Does SAC beat PPO?", [sac_vs_ppo(runs)]),
        Section(
            "Compute cost",
            [
                "The study ran one trial at a time on a CPU: PPO 30 min per trial, SAC 1 h "
                "(Hopper) and 6 h (HalfCheetah). Here every seed of a configuration runs in one "
                "program, so the cost per trial is the run's wall-clock (compile included) "
                "divided by its seeds.",
                cost(runs),
            ],
        ),
        Section(
            "The same policies in Gymnasium",
            [
                "Each seed's final policy played in Gymnasium's own v4 environment on CPU MuJoCo. "
                f"A seed is within tolerance when its Gymnasium mean is within {TOLERANCE:.0%} "
                f"of its MJX mean (for MJX returns nearer zero than {NEAR_ZERO:.0f}: within "
                f"{TOLERANCE * NEAR_ZERO:.0f} in absolute terms). Failed episodes: below half "
                "their own seed's median return.",
                gymnasium_section(runs),
            ],
        ),
        Section(
            "Robustness to perturbed physics",
            [robustness.section([r["dir"] for r in runs], out_dir)],
        ),
        Section(
            "Gaits",
            [
                "Labels from one deterministic episode per seed (the first the Gymnasium check "
                "played, or one in MJX where a run has no check; thresholds: "
                f"{th}).",
                gait_section(runs, th, say) if with_gaits else "Not computed (--no-gaits).",
            ],
            "gaits",
        ),
    ]


def markdown(parts: list[Section]) -> str:
    """report.md: the title, then each section's heading and blocks, a blank line after each."""
    lines = ["# rlbench report", ""]
    for part in parts:
        if part.title:
            lines += [f"## {part.title}", ""]
        for block in part.blocks:
            lines += [block, ""]
    return "\n".join(lines)


def write_report(
    run_dirs: list[str],
    out_dir: str,
    with_gaits: bool = True,
    th: gaits.GaitThresholds | None = None,
    say=None,
    study: dict | None = None,
) -> str:
    """report.md and report.html of the runs in ``out_dir``, from one list of sections;
    -> report.md's path."""
    from rlbench import report_html

    runs = load(run_dirs)  # every input is read (and refused if damaged) before any output
    os.makedirs(out_dir, exist_ok=True)
    parts = sections(runs, out_dir, with_gaits, th, say, study)
    path = os.path.join(out_dir, "report.md")
    results.atomic_write(path, markdown(parts))
    results.atomic_write(
        os.path.join(out_dir, "report.html"), report_html.page(parts, runs, out_dir)
    )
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
    p.add_argument("--study", default=None, help="a study's study.json: its section and timeline")
    args = p.parse_args(argv)
    th = gaits.GaitThresholds(
        **{f.name: getattr(args, f.name) for f in dataclasses.fields(gaits.GaitThresholds)}
    )
    from rlbench.console import interruptible, quiet

    quiet()
    interruptible(_report, args, th, name="rlbench.report")


def _report(args, th) -> None:
    say = lambda line: print(f"[rlbench.report] {line}", file=sys.stderr, flush=True)
    try:
        study = results.read_json(args.study) if args.study else None
        print(write_report(args.run_dirs, args.out, not args.no_gaits, th, say, study))
    except results.RunFileError as e:
        print(f"rlbench.report: {e}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
