"""Markdown tables for README from committed result files (so every README number has a source).

python benchmarks/tables.py benchmarks/results/*.json
"""

from __future__ import annotations

import json
import sys


def physics_table(rec: dict) -> str:
    lines = [
        f"Raw environment steps/s on {rec['device']} (JAX {rec['jax_version']}, {rec['date']}):",
        "",
        "| env | model | batch | env steps/s | ms per batched step | compile s |",
        "|---|---|---:|---:|---:|---:|",
    ]
    for r in rec["results"]:
        lines.append(
            f"| {r['env']} | {r['model']} | {r['batch']} | {r['env_steps_per_s']:,.0f} | "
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


def main(paths):
    for p in paths:
        rec = json.load(open(p))
        print(f"<!-- from {p} -->")
        print(physics_table(rec) if "results" in rec else grid_table(rec))
        print()


if __name__ == "__main__":
    main(sys.argv[1:])
