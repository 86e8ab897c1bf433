"""docs/results.md's robustness section, from the committed robustness records
(``results_doc.py`` puts it in the page)."""

from __future__ import annotations

import os

from benchmarks.results_doc import RESULTS, ROOT, _read

# each rlbench.robustness --out folder (its tables and figures) and the runs it covered, in its
# order; each run keeps its whole record in <run>/robustness.json (the folder's combined
# robustness.json is the same records, so it is not kept twice)
ROBUSTNESS_SETS = (
    (
        "robustness_cpu",
        (
            "runs/tuned_ppo_hopper_15m_4x8_h100",
            "studies/paper_10_h100/sac_hopper",
            "runs/tuned_ppo_halfcheetah_std0135_h100",
            "studies/paper_10_h100/sac_halfcheetah",
        ),
    ),
    ("robustness_suite_cpu", ("runs/suite_h200/walker2d_ppo", "runs/suite_h200/walker2d_sac")),
)
ROBUSTNESS_CHECK = "robustness_gymnasium_cpu.json"  # benchmarks/robustness_gymnasium.py


def robustness_section() -> list[str]:
    """The committed runs' robustness (``python -m rlbench.robustness ... --out``): a figure per
    environment, a row per run and perturbation, and the Gymnasium replays of some settings."""
    sets = []  # (folder, its records) of each set whose every run has its record
    for folder, runs in ROBUSTNESS_SETS:
        paths = [os.path.join(RESULTS, r, "robustness.json") for r in runs]
        if all(os.path.exists(p) for p in paths):
            sets.append((folder, [_read(p) for p in paths]))
    if not sets:
        return []
    records = [r for _, rs in sets for r in rs]
    folders = ", ".join(f"[{f}/](../benchmarks/results/{f}/)" for f, _ in sets)
    lines = [
        "## Robustness to perturbed physics",
        "",
        "Each seed's final policy on bodies perturbed one way at a time, 10 deterministic MJX "
        "episodes per seed and setting, mean over seeds of each seed's mean return "
        f"([methods](methods.md#robustness-to-perturbed-physics); records "
        f"in each run's directory, tables and figures in {folders}).",
        "",
    ]
    for folder, rs in sets:
        for env in dict.fromkeys(r["env"] for r in rs):
            lines += [
                f"![robustness on {env}](../benchmarks/results/{folder}/robustness_{env}.png)",
                "",
            ]
    lines += [
        "Share of the nominal return kept, averaged over the four physical perturbations (mass, "
        "friction, actuator gain, gravity) at each distance from nominal, and under observation "
        "noise:",
        "",
        "| run | algo | env | nominal | kept at x0.75 and x1.25 | kept at x0.5 and x1.5 | "
        "kept at noise 0.01 / 0.03 / 0.1 |",
        "|---|---|---|---:|---:|---:|---:|",
    ]
    for r in records:
        rel = os.path.relpath(os.path.join(ROOT, r["run"]), RESULTS)
        nominal = next(x["mean"] for x in r["curves"]["mass"] if x["value"] == 1.0)

        def kept(values, r=r, nominal=nominal):
            shares = [
                x["mean"] / nominal
                for kind in ("mass", "friction", "actuator_gain", "gravity")
                for x in r["curves"][kind]
                if x["value"] in values
            ]
            return sum(shares) / len(shares)

        noise = " / ".join(
            f"{x['mean'] / nominal:.0%}" for x in r["curves"]["obs_noise"] if x["value"] > 0
        )
        lines.append(
            f"| {rel} | {r['algo']} | {r['env']} | {nominal:,.0f} | {kept((0.75, 1.25)):.0%} | "
            f"{kept((0.5, 1.5)):.0%} | {noise} |"
        )
    lines += [
        "",
        "| run | algo | env | perturbation | values | returns |",
        "|---|---|---|---|---|---|",
    ]
    for r in records:
        rel = os.path.relpath(os.path.join(ROOT, r["run"]), RESULTS)
        for kind, rows in r["curves"].items():
            values = " / ".join(f"{x['value']:g}" for x in rows)
            rets = " / ".join("-" if x["mean"] is None else f"{x['mean']:,.0f}" for x in rows)
            lines.append(
                f"| [{rel}](../benchmarks/results/{rel}/) | {r['algo']} | {r['env']} | {kind} "
                f"| {values} | {rets} |"
            )
    check = os.path.join(RESULTS, ROBUSTNESS_CHECK)
    if os.path.exists(check):
        lines += [
            "",
            "The same policies on the same perturbed bodies in Gymnasium's own environment on CPU "
            f"MuJoCo ([{ROBUSTNESS_CHECK}](../benchmarks/results/{ROBUSTNESS_CHECK}); the model's "
            "own solver where the runs capped it):",
            "",
            "| run | setting | MJX | Gymnasium (episodes per seed) |",
            "|---|---|---:|---:|",
        ]
        for r in _read(check)["runs"]:
            rel = os.path.relpath(os.path.join(ROOT, r["run"]), RESULTS)
            for x in r["rows"]:
                setting = "nominal" if x["kind"] == "nominal" else f"{x['kind']} {x['value']:g}"
                lines.append(
                    f"| {rel} | {setting} | {x['mjx_mean']:,.0f} | "
                    f"{x['gymnasium_mean']:,.0f} ({r['episodes']}) |"
                )
    return [*lines, ""]
