"""The comparison report of saved runs, once, as a list of sections (``sections``), written as
report.md (``markdown``) and report.html (``rlbench.reporting.html``): training and evaluation
returns over seeds (against episodes, env steps and wall-clock), the final-return table (IQM with
a 95% stratified-bootstrap interval, worst and best seed, cost), the probability that SAC beats
PPO on each environment, the compute cost next to the study's, the Gymnasium check, robustness
and gait labels. It reads saved runs and episodes; what plays a policy is given to it.
"""

from __future__ import annotations

import dataclasses
import os

import numpy as np

from rlbench.analysis import gaits, sensitivity
from rlbench.analysis.curves import curves, name
from rlbench.analysis.format import finite, ret
from rlbench.envs import SUITE_ENVS
from rlbench.reporting import robustness
from rlbench.reporting.tables import (
    SEED_STUDY_HOURS,
    cost,
    gymnasium_section,
    no_eval_note,
    sac_vs_ppo,
    table,
)
from rlbench.storage import layout, results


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
        check = os.path.join(d, layout.GYMNASIUM_EVAL)
        gym = results.read_json(check) if os.path.exists(check) else None
        final = results.final_returns(results.mask_diverged(m))
        run = {"dir": d, "summary": s, "metrics": m, "final": final, "gymnasium": gym}
        runs.extend(sensitivity.views(run))  # a swept run: one run per combination of values
    return runs


def gait_section(runs: list[dict], th: gaits.GaitThresholds, episodes_of, say=None) -> str:
    """Gait labels of each run's first evaluation episode per seed, from ``episodes_of(run_dir)``
    (``rlbench.evaluation.gymnasium.first_episodes``: the episodes its Gymnasium check played where it saved
    them, else fresh MJX rollouts: the report plays nothing itself)."""

    lines = []
    for r in runs:
        s = r["summary"]
        has_policy = os.path.isdir(os.path.join(r["dir"], layout.CHECKPOINT)) or os.path.exists(
            os.path.join(r["dir"], results.POLICY_FILE)
        )
        if s["env"] not in SUITE_ENVS or not has_policy:
            continue
        if not finite(r["final"]).size:
            lines.append(f"- {name(r)}: {results.no_return(r['summary'])}; no policy to label")
            continue
        if say:
            say(f"gaits: one episode per seed of {name(r)}")
        ro = episodes_of(r["dir"])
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
    episodes_of=None,
    th: gaits.GaitThresholds | None = None,
    say=None,
    study: dict | None = None,
) -> list[Section]:
    """The report, once, as a list of sections: report.md and report.html are both written
    from it (``markdown``, ``rlbench.reporting.html.page``). Draws the figures into ``out_dir``.
    ``episodes_of(run_dir)``: each seed's first evaluation episode, for the gait labels (None:
    no labels)."""
    from rlbench.evaluation.gymnasium import NEAR_ZERO
    from rlbench.evaluation.gymnasium import TRANSFER_TOLERANCE as TOLERANCE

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
                "played, where the run kept it, else one in MJX; thresholds: "
                f"{th}).",
                gait_section(runs, th, episodes_of, say)
                if episodes_of
                else "Not computed (--no-gaits).",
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
    episodes_of=None,
    th: gaits.GaitThresholds | None = None,
    say=None,
    study: dict | None = None,
) -> str:
    """report.md and report.html of the runs in ``out_dir``, from one list of sections;
    ``episodes_of`` as ``sections``'. -> report.md's path."""
    from rlbench.reporting import html

    runs = load(run_dirs)  # every input is read (and refused if damaged) before any output
    os.makedirs(out_dir, exist_ok=True)
    parts = sections(runs, out_dir, episodes_of, th, say, study)
    path = os.path.join(out_dir, "report.md")
    results.atomic_write(path, markdown(parts))
    results.atomic_write(os.path.join(out_dir, "report.html"), html.page(parts, runs, out_dir))
    return path
