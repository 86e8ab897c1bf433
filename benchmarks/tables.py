"""Markdown tables for README from committed result files (so every README number has a source).

python benchmarks/tables.py benchmarks/results/*.json
"""

from __future__ import annotations

import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks import brax_compare  # noqa: E402
from benchmarks.common import markdown_table  # noqa: E402


def physics_table(rec: dict) -> str:
    lines = [
        f"Raw environment steps/s on {rec['device']} (JAX {rec['jax_version']}, {rec['date']}"
        + (f", XLA_FLAGS `{rec['xla_flags']}`" if rec.get("xla_flags") else "")
        + "):",
        "",
        "| env | model | solver | batch | env steps/s | ms per batched step | compile s |",
        "|---|---|---|---:|---:|---:|---:|",
    ]
    for r in rec["results"]:
        lines.append(
            f"| {r['env']} | {r['model']} | {r.get('solver', 'default')} | {r['batch']} | "
            f"{r['env_steps_per_s']:,.0f} | "
            f"{r['latency_ms_per_step']:.3f} | {r['compile_s']:.1f} |"
        )
    return "\n".join(lines)


def grid_table(rec: dict) -> str:
    lines = [
        f"Training runs on {rec['device']} (JAX {rec['jax_version']}, {rec['date']}):",
        "",
        "| run | seeds | env steps/seed | final return (mean ± std) | complete | compile s | run s "
        "| env steps/s (all seeds) |",
        "|---|---:|---:|---:|---|---:|---:|---:|",
    ]
    for r in rec["runs"]:
        s = r["summary"]
        if not s:
            lines.append(f"| {r['label']} | | | failed (rc {r['returncode']}) | | | | |")
            continue
        lines.append(
            f"| {r['label']} | {s['seeds']} | {s['env_steps_per_seed']:,} | "
            f"{s['final_return_mean']:.0f} ± {s['final_return_std']:.0f} | {s['complete']} | "
            f"{s['compile_seconds']:.0f} | {s['run_seconds']:.0f} | "
            f"{s['env_steps_per_second']:,.0f} |"
        )
    return "\n".join(lines)


GENERIC = {  # result kind (a key its rows have) -> README columns
    "speedup_vs_sequential": [
        "preset",
        "seeds",
        "run_s",
        "cost_vs_1_seed",
        "speedup_vs_sequential",
        "env_steps_per_s",
    ],
    "phase": ["preset", "phase", "ms_per_step", "share_of_step"],
    "steady_ratio": brax_compare.TABLE_COLUMNS,
    "efficiency": ["mode", "devices", "seeds", "run_s", "env_steps_per_s", "efficiency"],
}


def generic_table(rec: dict, columns: list[str]) -> str:
    title = f"On {rec['device']} (JAX {rec['jax_version']}, {rec['date']}):"
    return title + "\n\n" + markdown_table(rec["results"], columns, missing="")


def table(rec: dict) -> str:
    if "runs" in rec:
        return grid_table(rec)
    first = rec["results"][0] if rec["results"] else {}
    if "model" in first:
        return physics_table(rec)
    for key, columns in GENERIC.items():
        if key in first:
            return generic_table(rec, columns)
    raise ValueError("unknown result file")


def main(paths):
    for p in paths:
        with open(p) as f:
            rec = json.load(f)
        print(f"<!-- from {p} -->")
        print(table(rec))
        print()


if __name__ == "__main__":
    main(sys.argv[1:])
