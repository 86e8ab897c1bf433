"""Robustness records (``rlbench.evaluation.robustness``) as a reader sees them: a table per
perturbation, a figure per environment (return against each perturbation, one line per run,
mean over seeds with its 95% bootstrap interval), a report's section, and ``write`` for the
folder ``python -m rlbench.robustness --out`` fills."""

from __future__ import annotations

import os

import numpy as np

from rlbench.analysis.format import ret
from rlbench.evaluation.robustness import DEFINITIONS, KINDS, RESULT_FILE
from rlbench.storage import results


def table(records: list[dict], level: str = "##") -> str:
    """Per kind (a heading of ``level``), a row per run: its mean return at each value."""
    parts = []
    for kind in KINDS:
        values = [row["value"] for row in records[0]["curves"][kind]]
        head = " | ".join(f"{v:g}" for v in values)
        parts += [f"{level} {kind}", "", f"| run | algo | env | {head} |"]
        parts.append("|---|---|---|" + "---:|" * len(values))
        for rec in records:
            cells = " | ".join(
                "" if row["mean"] is None else ret(row["mean"]) for row in rec["curves"][kind]
            )
            name = os.path.basename(os.path.normpath(rec["run"]))
            parts.append(f"| {name} | {rec['algo']} | {rec['env']} | {cells} |")
        parts.append("")
    return "\n".join(parts)


def section(run_dirs: list[str], out_dir: str) -> str:
    """A report's robustness part: per environment, the figure of every run evaluated
    (``RESULT_FILE`` in its directory, e.g. PPO's beside SAC's) and the tables."""
    records = [
        results.read_json(os.path.join(d, RESULT_FILE))
        for d in dict.fromkeys(run_dirs)
        if os.path.exists(os.path.join(d, RESULT_FILE))
    ]
    if not records:
        return "Not evaluated (`python -m rlbench.robustness RUN...`)."
    parts = [" ".join(DEFINITIONS.split()), ""]
    for env in dict.fromkeys(r["env"] for r in records):
        of_env = [r for r in records if r["env"] == env]
        fig = draw(of_env, os.path.join(out_dir, f"robustness_{env}.png"))
        parts += [f"![robustness on {env}]({os.path.basename(fig)})", "", table(of_env, "###"), ""]
    return "\n".join(parts)


def draw(records: list[dict], path: str) -> str:
    """robustness.png: one panel per kind, return against its value, one line per run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(KINDS), figsize=(4 * len(KINDS), 3.6), squeeze=False)
    for ax, kind in zip(axes[0], KINDS, strict=True):
        for rec in records:
            rows = [row for row in rec["curves"][kind] if row["mean"] is not None]
            x = np.asarray([row["value"] for row in rows])
            m = np.asarray([row["mean"] for row in rows])
            lo = np.asarray([row["ci95"][0] for row in rows])
            hi = np.asarray([row["ci95"][1] for row in rows])
            label = (
                f"{os.path.basename(os.path.normpath(rec['run']))} ({rec['algo']}, {rec['env']})"
            )
            (line,) = ax.plot(x, m, marker="o", label=label)
            ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.2)
        ax.set_xlabel("noise std" if kind == "obs_noise" else f"{kind} x")
        ax.set_title(kind)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("return (mean over seeds, 95% CI)")
    axes[0][-1].legend(fontsize=7)
    fig.tight_layout()
    results.write_png(path, fig, dpi=110)
    plt.close(fig)
    return path


def write(out: str, records: list[dict], say=print) -> None:
    """``out``/robustness.json (every run), robustness.md (a table per perturbation) and
    robustness_<env>.png (a figure per environment)."""
    os.makedirs(out, exist_ok=True)
    results.write_json(os.path.join(out, RESULT_FILE), {"runs": records})
    text = "# Robustness to perturbed physics\n\n" + table(records)
    results.atomic_write(os.path.join(out, "robustness.md"), text)
    for env in dict.fromkeys(r["env"] for r in records):
        draw([r for r in records if r["env"] == env], os.path.join(out, f"robustness_{env}.png"))
    say(f"wrote {os.path.join(out, 'robustness.md')} and a figure per environment")
