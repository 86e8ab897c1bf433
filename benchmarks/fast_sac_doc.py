"""The fast-SAC sections of docs/results.md and their figures, from the committed runs
(``results_doc.py`` puts them in the page and writes the figures):

- fast SAC beside tuned PPO, each run alone on one card (runs/fast_sac_h200/), and the README
  figure of return against compile + training seconds, one panel per body;
- fast SAC on Hopper, one change at a time from its preset (runs/fast_sac_hopper_h100/).
"""

from __future__ import annotations

import os

from benchmarks.results_doc import RESULTS, _read

PAIR = "runs/fast_sac_h200"  # benchmarks/plans/fast_sac.toml, one run at a time on one H200
DIAGNOSIS = "runs/fast_sac_hopper_h100"  # benchmarks/plans/fast_sac_hopper.toml on one H100
STUDY = "studies/paper_10_h100"  # the study's SAC, for scale where it fits the axis
BODIES = ("hopper", "halfcheetah")
# other fast SAC forms run beside a body's pair: (directory suffix, label)
FORMS = {"hopper": (("4x4096", "fast SAC, 4 updates of 4,096"),)}
# each change of the diagnosis, in the order the table and figure give them
CHANGES = (
    ("init_alpha", "algo.init_alpha=1.0", "the base (in the init_alpha sweep)"),
    ("init_alpha", "algo.init_alpha=0.1", "initial temperature 0.1"),
    ("init_alpha", "algo.init_alpha=0.01", "initial temperature 0.01"),
    (
        "target_entropy",
        "algo.target_entropy=-1.5",
        "target entropy -1.5 (half the action dims, negated)",
    ),
    ("target_entropy", "algo.target_entropy=0.0", "target entropy 0"),
    ("normalize_obs", None, "observation normalisation"),
    ("reward_scale", "algo.reward_scale=3.0", "reward scale 3"),
    ("reward_scale", "algo.reward_scale=10.0", "reward scale 10"),
    ("buffer_4m", None, "buffer of 4M transitions"),
    ("envs_256", None, "256 environments (4x the updates per sample)"),
    ("updates_16", None, "16 updates per vectorised step"),
    ("updates_32", None, "32 updates per vectorised step"),
    ("updates_64_batch_1024", None, "64 updates of 1,024 per vectorised step"),
)


def _curve(run_dir: str, trials: list[int] | None = None):
    """(env steps, training seconds, mean over the trials of the evaluation) at each
    evaluation of a run's metrics; ``trials``: the rows of one swept value (None: all)."""
    import numpy as np

    from rlbench.storage.results import read_metrics

    m = read_metrics(run_dir)
    ev = m["eval_return"] if trials is None else m["eval_return"][trials]
    at = np.nonzero(np.isfinite(ev[0]))[0]
    return m["env_steps"][0, at], m["wall_seconds"][0, at], ev[:, at].mean(0)


def _trials(summary: dict, value: str | None) -> list[int] | None:
    """The trial rows of one swept value (``algo.FIELD=V``), or None for a plain run."""
    if value is None:
        return None
    field, v = value.split("=")
    return [t["trial"] for t in summary["sweep"]["trials"] if t[field] == float(v)]


def diagnosis_rows() -> list[tuple[str, str, dict, tuple]]:
    """(run name, label, summary, curve) per change that was run."""
    out = []
    for name, value, label in CHANGES:
        d = os.path.join(RESULTS, DIAGNOSIS, name)
        if os.path.exists(os.path.join(d, "summary.json")):
            s = _read(os.path.join(d, "summary.json"))
            out.append((name, label, s, _curve(d, _trials(s, value))))
    return out


def diagnosis_section() -> list[str]:
    rows = diagnosis_rows()
    if not rows:
        return []
    marks = (921_600, 1_228_800, 1_536_000, 1_843_200)
    lines = [
        "## Fast SAC on Hopper, one change at a time",
        "",
        "HalfCheetah's form of fast SAC on Hopper (`experiment=fast_sac_hopper "
        "algo.updates_per_step=4 algo.batch_size=4096`: 1,024 environments, 4 updates of 4,096 "
        "per vectorised step) with one change each, 2 seeds, on one H100 (`benchmarks/plans/fast_sac_hopper.toml`"
        f", runs in [{DIAGNOSIS}](../benchmarks/results/{DIAGNOSIS}/), one record per call in "
        "[fast_sac_hopper_h100.json](../benchmarks/results/fast_sac_hopper_h100.json)). Scalar "
        "changes were sweeps, every value beside the preset's in one program. Four runs shared the "
        "card at a time (the last call two), and each call's deadline stopped them between 1.2M "
        "and 2.5M of their planned 3.07M steps, so compare returns at equal steps; their seconds "
        "are contended. Mean deterministic evaluation over the seeds (these runs keep their "
        "policies' sha256, not the files):",
        "",
        "| change | " + " | ".join(f"at {m / 1e6:.2f}M steps" for m in marks) + " | last: steps, "
        "training s, return |",
        "|---|" + "---:|" * (len(marks) + 1),
    ]
    for _, label, _, (steps, secs, ret) in rows:
        at = {int(s): r for s, r in zip(steps, ret, strict=True)}
        cells = [f"{at[m]:,.0f}" if m in at else "" for m in marks]
        last = f"{steps[-1] / 1e6:.2f}M, {secs[-1]:,.0f}, {ret[-1]:,.0f}"
        lines.append(f"| {label} | " + " | ".join(cells) + f" | {last} |")
    lines += [
        "",
        "![fast SAC on Hopper, one change at a time](fast_sac_hopper.png)",
        "",
    ]
    return lines


def diagnosis_figure(path: str) -> None:
    """docs/fast_sac_hopper.png: each change's evaluation against steps and training seconds."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rlbench.storage import results

    rows = diagnosis_rows()
    if not rows:
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for name, label, _, (steps, secs, ret) in rows:
        style = "-" if name.startswith("updates") or name == "envs_256" else ":"
        axes[0].plot(steps / 1e6, ret, style, marker=".", label=label)
        axes[1].plot(secs, ret, style, marker=".", label=label)
    axes[0].set_xlabel("env steps per seed (M)")
    axes[1].set_xlabel("training seconds (contended: 2-4 runs shared one H100)")
    for ax in axes:
        ax.set_ylabel("evaluation return (mean of 2 seeds)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=6)
    fig.suptitle("Fast SAC on Hopper: one change at a time from HalfCheetah's form")
    fig.tight_layout()
    results.write_png(path, fig, dpi=90)
    plt.close(fig)


def _pair(body: str) -> dict[str, str]:
    """{label: dir} of a body's committed one-card runs: fast SAC's preset, any other fast SAC
    form measured beside it (FORMS), and tuned PPO."""
    names = [("fast SAC", f"fast_sac_{body}")]
    names += [(label, f"fast_sac_{body}_{suffix}") for suffix, label in FORMS.get(body, ())]
    names.append(("tuned PPO", f"tuned_ppo_{body}"))
    out = {}
    for label, name in names:
        d = os.path.join(RESULTS, PAIR, name)
        if os.path.exists(os.path.join(d, "summary.json")):
            out[label] = d
    return out


def _at(curve, seconds: float):
    """The last evaluation at or before ``seconds`` of (seconds, returns), or None."""
    secs, ret = curve
    before = [r for s, r in zip(secs, ret, strict=True) if s <= seconds]
    return before[-1] if before else None


def pair_section() -> list[str]:
    lines = [
        "## Fast SAC beside tuned PPO on one card",
        "",
        "`experiment=fast_sac_<body>` and `experiment=tuned_ppo_<body>`, 5 seeds each, one run at "
        "a time on one H200 (`benchmarks/plans/fast_sac.toml`; runs in "
        f"[{PAIR}](../benchmarks/results/{PAIR}/)). Seconds are the run's compile and training "
        "(the process's clock less start-up and file writing); the returns at PPO's seconds are "
        "fast SAC's last evaluation by then. Gymnasium: the final policies replayed on CPU "
        "MuJoCo (10 episodes per seed). Fast SAC on Hopper is its preset (64 updates of 1,024 "
        "per vectorised step, 3.07M steps) and, beside it, HalfCheetah's form (4 updates of "
        "4,096, 10.24M steps). These runs keep their policies' sha256, their Gymnasium replays as "
        "recorded (the replayable tuned PPO runs are runs/tuned_ppo_*_h100).",
        "",
        "| body | run | compile s | training s | MJX final | Gymnasium | fast SAC at PPO's "
        "training s | at PPO's compile + training s |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for body in BODIES:
        pair = _pair(body)
        if "fast SAC" not in pair or "tuned PPO" not in pair:
            continue
        ppo_s = _read(os.path.join(pair["tuned PPO"], "summary.json"))
        for label, d in pair.items():
            s = _read(os.path.join(d, "summary.json"))
            g = _read(os.path.join(d, "gymnasium_eval.json"))
            rel = os.path.relpath(d, RESULTS)
            extra = ["", ""]
            if label.startswith("fast SAC"):
                sac = _process_curve(d)
                train_only = _at((sac[0] - s["compile_seconds"], sac[1]), ppo_s["run_seconds"])
                whole = _at(sac, ppo_s["compile_seconds"] + ppo_s["run_seconds"])
                extra = [f"{x:,.0f}" if x is not None else "-" for x in (train_only, whole)]
            lines.append(
                f"| {body} | [{label}](../benchmarks/results/{rel}/) | {s['compile_seconds']:,.0f} "
                f"| {s['run_seconds']:,.0f} | {s['final_return_mean']:,.0f} ± "
                f"{s['final_return_std']:,.0f} | {g['gymnasium_mean']:,.0f} ± "
                f"{g['gymnasium_std']:,.0f} | {extra[0]} | {extra[1]} |"
            )
    return [*lines, "", "![fast SAC beside tuned PPO](fast_sac_vs_ppo.png)", ""]


def _process_curve(run_dir: str):
    """(compile + training seconds, mean evaluation over seeds) at each evaluation."""
    _, secs, ret = _curve(run_dir)
    return secs + _read(os.path.join(run_dir, "summary.json"))["compile_seconds"], list(ret)


def pair_figure(path: str) -> None:
    """docs/fast_sac_vs_ppo.png (README's figure): return against compile + training seconds,
    fast SAC beside tuned PPO on one card, and the 10-seed study's SAC where it fits the axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rlbench.storage import results

    bodies = [b for b in BODIES if {"fast SAC", "tuned PPO"} <= set(_pair(b))]
    fig, axes = plt.subplots(1, len(bodies), figsize=(5.5 * len(bodies), 3.8), squeeze=False)
    for ax, body in zip(axes[0], bodies, strict=True):
        limit = 0.0
        for label, d in _pair(body).items():
            secs, ret = _process_curve(d)
            limit = max(limit, secs[-1])
            color = "C1" if label == "tuned PPO" else "C0" if label == "fast SAC" else "C2"
            ax.plot(secs, ret, marker=".", color=color, label=f"{label} (H200, alone)")
        study = os.path.join(RESULTS, STUDY, f"sac_{body}")
        if os.path.exists(study):
            secs, ret = _process_curve(study)
            keep = secs <= limit
            ax.plot(
                secs[keep],
                [r for r, k in zip(ret, keep, strict=True) if k],
                ":",
                marker=".",
                color="C3",
                label="study's SAC (H100, 6 runs under MPS)",
            )
        ax.set_title(body)
        ax.set_xlabel("compile + training seconds")
        ax.set_ylabel("evaluation return (mean over seeds)")
        ax.grid(alpha=0.3)
        ax.set_ylim(top=ax.get_ylim()[1] * 1.3)  # room for the legend above the curves
        ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    results.write_png(path, fig, dpi=90)
    plt.close(fig)
