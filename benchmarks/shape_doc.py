"""docs/results.md's section on PPO's rollout shape on Hopper and its figure
(docs/rollout_shape.png), from the committed runs (``results_doc.py`` puts them in the page)."""

from __future__ import annotations

import glob
import os

from benchmarks.results_doc import RESULTS, _config, _form, _pm, _read, _solver, eval_curve

SHAPES = "runs/ppo_hopper_rollout_shape_cpu"


def shape_rows() -> list[tuple[str, int, int, list[float]]]:
    """(run, environments, steps per environment, final returns per seed) of the study PPO's
    rollout-shape runs on Hopper: the same 2,048 samples per update, collected in other shapes."""
    out = []
    for path in sorted(glob.glob(os.path.join(RESULTS, SHAPES, "*", "summary.json"))):
        d = os.path.dirname(path)
        s, cfg = _read(path), _config(d)
        if s["env_steps_per_seed"] != 98_304:
            continue
        a = cfg["algo"]
        out.append(
            (os.path.basename(d), a["num_envs"], a["rollout_steps"], s["final_return_per_seed"])
        )
    return sorted(out, key=lambda r: r[2])


ABLATION = "runs/ppo_hopper_ablation_h200"
# the same plan's runs to 1M steps, each alone on one GPU (the card is in each summary)
ALONE = ("runs/ppo_hopper_shape_h100", "runs/ppo_hopper_shape_h200")
# the one-environment form and the study's GPU form at an earlier commit, beside the ablation
REFERENCES = ("runs/paper_ppo_hopper_cpu", "studies/paper_10_h100/ppo_hopper")
CHECKPOINTS = (124_928, 249_856, 499_712, 999_424)  # evaluation steps every run shares


def _factor(rel: str, cfg: dict) -> str:
    a = cfg["algo"]
    if rel in REFERENCES:
        return "one environment" if a["num_envs"] == 1 else "study's GPU form (10-seed study)"
    return ", ".join([f"solver {_solver(cfg)}", *_extras(cfg)])


def _extras(cfg: dict) -> list[str]:
    """The factors a run changes beside its shape and solver, in words."""
    a = cfg["algo"]
    parts = ["staggered starts"] if a.get("stagger_starts") else []
    if a.get("advantage_norm_over", "minibatch") == "batch":
        parts.append("advantages normalised over the rollout")
    return parts


def _run_dirs(*folders: str) -> list[str]:
    """The references' run directories, then each folder's runs (those with a summary)."""
    dirs = [os.path.join(RESULTS, r) for r in REFERENCES]
    for folder in folders:
        dirs += sorted(
            os.path.dirname(p)
            for p in glob.glob(os.path.join(RESULTS, folder, "*", "summary.json"))
        )
    return dirs


def ablation_rows() -> list[tuple[str, dict, dict, dict[int, list[float]]]]:
    """(run, config, summary, evaluation curve) of the Hopper PPO ablation and its references."""
    dirs = _run_dirs(ABLATION, *ALONE)
    out = []
    for d in dirs:
        if os.path.exists(os.path.join(d, "summary.json")):
            rel = os.path.relpath(d, RESULTS)
            out.append((rel, _config(d), _read(os.path.join(d, "summary.json")), eval_curve(d)))
    return out


def _mean_ci(values: list[float]) -> tuple[float, float, float]:
    """Mean over seeds and its 95% bootstrap interval."""
    import numpy as np

    from rlbench.analysis.stats import stratified_bootstrap_ci

    x = np.asarray(values, float)
    lo, hi = stratified_bootstrap_ci(x, statistic=np.mean)
    return float(x.mean()), lo, hi


def shape_figure(path: str) -> None:
    """docs/rollout_shape.png: the study PPO's return on Hopper against how its 2,048 samples per
    update are collected, at the first evaluation every run reached (mean over seeds with its 95%
    bootstrap interval, and each seed), and the evaluation curve (mean over seeds) of each form
    run to 1M steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rlbench.storage import results

    rows = ablation_rows()
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4))
    at = CHECKPOINTS[0]
    ticks = []
    for rel, cfg, s, curve in rows:
        seeds = curve.get(at, [])
        if not seeds:
            continue
        i = len(ticks)
        ticks.append(_label(rel, cfg, s))
        mean, lo, hi = _mean_ci(seeds)
        left.errorbar(
            [i], [mean], yerr=[[mean - lo], [hi - mean]], fmt="o", color="tab:blue", capsize=4
        )
        left.scatter([i] * len(seeds), seeds, color="tab:gray", alpha=0.5, s=12)
    curves = {rel: curve for rel, _, _, curve in rows}
    for rel, cfg, s, _ in long_rows():
        curve = curves[rel]
        steps = sorted(curve)
        mean = [sum(curve[k]) / len(curve[k]) for k in steps]
        right.plot(steps, mean, marker=".", label=_label(rel, cfg, s))
    left.set_xticks(range(len(ticks)), ticks, rotation=35, ha="right", fontsize=7)
    left.set_ylabel(f"evaluation return at {at:,} steps")
    left.set_title("Return against rollout shape (95% interval)", fontsize=9)
    right.set_xlabel("environment steps per seed")
    right.set_ylabel("evaluation return (mean over seeds)")
    right.set_title("Learning curves of the forms run to 1M steps", fontsize=9)
    right.legend(fontsize=6)
    for ax in (left, right):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    results.write_png(path, fig, dpi=90)
    plt.close(fig)


def _name(cfg: dict) -> str:
    """A run's form and the factors it changes: "256 x 8 staggered"."""
    a = cfg["algo"]
    extra = {"model": " model solver"}.get(_solver(cfg), "")
    if a.get("stagger_starts"):
        extra += " staggered"
    if a.get("advantage_norm_over", "minibatch") == "batch":
        extra += " batch-norm adv"
    return _form(cfg) + extra


def _label(rel: str, cfg: dict, summary: dict) -> str:
    """A figure label: the run's form and where it ran ("32 x 64 (H100 alone)")."""
    if rel in REFERENCES:
        return _form(cfg) + (" (CPU)" if cfg["algo"]["num_envs"] == 1 else " (study)")
    return _name(cfg) + f" ({_card(summary)}{' alone' if rel.startswith(ALONE) else ''})"


def long_rows() -> list[tuple[str, dict, dict, dict | None]]:
    """(run, config, summary, Gymnasium replay) of every form run to 1M steps: the
    one-environment form, the study's GPU form and the runs made alone on one GPU, by segment
    length (the prose and the 1M table read these)."""
    out = []
    for d in _run_dirs(*ALONE):
        g = os.path.join(d, "gymnasium_eval.json")
        row = (os.path.relpath(d, RESULTS), _config(d), _read(os.path.join(d, "summary.json")))
        out.append((*row, _read(g) if os.path.exists(g) else None))
    return sorted(out, key=lambda r: r[1]["algo"]["rollout_steps"])


def _long_table(rows) -> list[str]:
    """Each 1M-step form: its final return with the 95% interval of the mean, its Gymnasium
    replay, and its compile and training seconds on the card named."""
    lines = [
        "| run | form | seeds | final return | 95% interval | Gymnasium (within 10%) | card "
        "| compile + train, s |",
        "|---|---|---:|---:|---|---:|---|---:|",
    ]
    for rel, cfg, s, g in rows:
        mean, lo, hi = _mean_ci(s["final_return_per_seed"])
        gym = ""
        if g:
            within = g["within_tolerance_per_seed"]
            gym = f"{_pm(g['gymnasium_mean'], g['gymnasium_std'])} ({sum(within)}/{len(within)})"
        lines.append(
            f"| [{rel}](../benchmarks/results/{rel}/) | {_name(cfg)} | {s['seeds']} "
            f"| {_pm(s['final_return_mean'], s['final_return_std'])} | {lo:,.0f} to {hi:,.0f} "
            f"| {gym} | {s['device']['device_kind']} "
            f"| {s['compile_seconds']:,.0f} + {s['run_seconds']:,.0f} |"
        )
    return lines


def _card(summary: dict) -> str:
    """The card's short name: H100 from "NVIDIA H100 80GB HBM3"."""
    return summary["device"]["device_kind"].removeprefix("NVIDIA ").split()[0]


def _long_prose(rows) -> str:
    """What the 1M-step forms show, its numbers read from the runs."""
    by_run = {rel: (cfg, s) for rel, cfg, s, _ in rows}
    one, (study_cfg, study) = by_run[REFERENCES[0]][1], by_run[REFERENCES[1]]
    alone = [(_name(cfg), cfg, s) for rel, (cfg, s) in by_run.items() if rel not in REFERENCES]
    forms = [row for row in alone if row[0] == _form(row[1])]  # the shape alone, no other factor
    variants = [row for row in alone if row[0] != _form(row[1])]
    ends = ", ".join(
        f"{f} {_pm(s['final_return_mean'], s['final_return_std'])}" for f, _, s in forms
    )
    cards = {_card(s) for _, _, s in forms}
    times = ", ".join(
        f"{f} {s['run_seconds']:,.0f} s" + ("" if len(cards) == 1 else f" ({_card(s)})")
        for f, _, s in forms
    ) + (f", each alone on an {cards.pop()}" if len(cards) == 1 else "")
    low, high = _mean_ci(one["final_return_per_seed"])[1:]
    below = [
        f
        for f, _, s in alone + [(_form(study_cfg), study_cfg, study)]
        if _mean_ci(s["final_return_per_seed"])[2] < low
    ]
    near = [
        (f, cfg, s)
        for f, cfg, s in forms
        if abs(s["final_return_mean"] / one["final_return_mean"] - 1) <= 0.1
    ]
    if not below:
        apart = "Every form's interval overlaps that one."
    elif len(below) == 1:
        apart = f"Only {below[0]}'s interval lies wholly below that one; the others overlap it."
    else:
        apart = (
            f"The intervals of {', '.join(below[:-1])} and {below[-1]} lie wholly below that "
            "one; the others overlap it."
        )
    cheapest = min(near, key=lambda row: row[2]["run_seconds"]) if near else None
    keeps = ""
    if cheapest:
        a = cheapest[1]["algo"]
        keeps = (
            f"Within 10% of the one-environment mean end {' and '.join(f for f, _, _ in near)}; "
            f"the cheaper, {cheapest[0]} (`algo.num_envs={a['num_envs']} "
            f"algo.rollout_steps={a['rollout_steps']}`), is the form that keeps the study's PPO "
            "what it is on Hopper. "
        )
    others = "".join(
        f"With {', '.join(_extras(cfg))} at {_form(cfg)} "
        f"({_card(s)} alone) the run "
        f"ends at {_pm(s['final_return_mean'], s['final_return_std'])}, against the study "
        f"form's {_pm(study['final_return_mean'], study['final_return_std'])}: "
        + (
            "no better. "
            if s["final_return_mean"] <= study["final_return_mean"]
            else "higher, its interval "
            + ("apart. " if f in below else "overlapping the one-environment form's. ")
        )
        for f, cfg, s in variants
    )
    return (
        f"Every form run to 1M steps is in the table below: {len(alone)} made one at a time, "
        "each alone on one GPU, the study's 256 x 8 (its seconds contended: five other runs "
        "shared the card) and the one-environment form on the CPU. The return rises with the "
        "segment's length: the study's 256 x 8 ends at "
        f"{_pm(study['final_return_mean'], study['final_return_std'])}, then {ends}, against the "
        f"one-environment form's {_pm(one['final_return_mean'], one['final_return_std'])} "
        f"(95% interval {low:,.0f} to {high:,.0f}). {apart} {keeps}{others}The price of a "
        f"longer segment is time, the steps made in sequence per update: training took {times}, "
        "where the whole 10-seed study, its 256 x 8 PPO Hopper among five other runs on the "
        "card, took 24.5 min. The study's GPU presets keep 256 x 8, the form its committed "
        "studies ran."
    )


def shape_section() -> list[str]:
    import numpy as np

    long = long_rows()

    lines = [
        "## PPO's rollout shape on Hopper",
        "",
        "The study's PPO with GAE on Hopper, 5 seeds, its hyperparameters and 2,048 samples per "
        "update throughout, collected as environments x steps per environment. One factor at a "
        "time: the rollout shape (solver capped), and at the study's GPU shape, 256 x 8, the "
        "solver cap off, episodes started at staggered points of their time limit "
        "(`algo.stagger_starts`) and advantages normalised over the whole rollout instead of each "
        "minibatch (`algo.advantage_norm_over=batch`). Returns are each seed's deterministic "
        "evaluation at the steps named (mean ± std over seeds). The GPU runs are "
        f"[{ABLATION}](../benchmarks/results/{ABLATION}/), from "
        "`benchmarks/plans/learning.toml` on one H200 "
        "([ppo_hopper_ablation_h200.json](../benchmarks/results/ppo_hopper_ablation_h200.json)); "
        "six of them shared the GPU for most of their training, so their wall-clocks above are "
        "contended. Those that stopped before 1M steps are the plan's to run again; their "
        "checkpoints were not kept, so they start over. The plan's runs made one at a time, "
        "each alone on one GPU, are "
        + " and ".join(f"[{d}](../benchmarks/results/{d}/)" for d in ALONE)
        + " ([ppo_hopper_shape_h100.json](../benchmarks/results/ppo_hopper_shape_h100.json), 16 x "
        "128, whose \"stopped or failed\" is the call's deadline arriving in the run's last "
        "chunk, which the run finished: its summary.json says complete, and drive.py now records "
        "such a step as complete; [ppo_hopper_shape_64x32_32x64_h100.json]"
        "(../benchmarks/results/ppo_hopper_shape_64x32_32x64_h100.json), 64 x 32 and 32 x 64; "
        "[ppo_hopper_shape_staggered_h200.json]"
        "(../benchmarks/results/ppo_hopper_shape_staggered_h200.json), 256 x 8 with staggered "
        "starts on one H200).",
        "",
        "What the runs show: at 256 x 8 none of the three factors moves the return off the others "
        "at any shared step, and the run with the solver cap off, the only 256 x 8 run of the "
        "ablation to reach 1M steps, ends far below the one-environment form. The rollout shape "
        "does. A segment of 8 steps ends long before GAE's horizon (about 17 steps at gamma 0.99, "
        "lambda 0.95), so nearly every advantage leans on the value function's bootstrap, which "
        "is poorest early in training; both variants bootstrap truncated "
        "segments from V of the last state (`rlbench/core/ops.py`, tested against a NumPy loop).",
        "",
        _long_prose(long),
        "",
        *_long_table(long),
        "",
        "![return against rollout shape](rollout_shape.png)",
        "",
        "| run | form | factor | card | steps reached | "
        + " | ".join(f"at {c:,}" for c in CHECKPOINTS)
        + " |",
        "|---|---|---|---|---:|" + "---:|" * len(CHECKPOINTS),
    ]
    for rel, cfg, s, curve in ablation_rows():
        cells = []
        for c in CHECKPOINTS:
            v = curve.get(c)
            cells.append(_pm(float(np.mean(v)), float(np.std(v))) if v else "")
        lines.append(
            f"| [{rel}](../benchmarks/results/{rel}/) | {_form(cfg)} | {_factor(rel, cfg)} "
            f"| {s['device']['device_kind']} | {s['env_steps_per_seed']:,} | "
            + " | ".join(cells)
            + " |"
        )
    lines += [
        "",
        "At a smaller scale, on the CPU, 98,304 steps per seed with the solver capped "
        f"([{SHAPES}](../benchmarks/results/{SHAPES}/), `run.sh` there has the commands):",
        "",
        "| shape | seeds | final returns |",
        "|---|---:|---|",
    ]
    for _, envs, steps, finals in shape_rows():
        lines.append(
            f"| {envs} envs x {steps} | {len(finals)} | {', '.join(f'{x:,.0f}' for x in finals)} |"
        )
    return lines
