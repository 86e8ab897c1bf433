"""What every benchmark records about where it ran, and its markdown table."""

from __future__ import annotations

import os
import platform
from datetime import UTC, datetime


def environment_record(argv) -> dict:
    import jax

    from rlbench.run import _git_revision, _versions

    d = jax.devices()[0]
    return {
        "device": d.device_kind,
        "platform": d.platform,
        "device_count": jax.device_count(),
        "jax_version": jax.__version__,
        "versions": _versions(),
        "host": platform.node(),
        "cpu_count": os.cpu_count(),
        "matmul_precision": str(jax.config.jax_default_matmul_precision),
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "git_revision": _git_revision(),
        "command": " ".join(["python", *argv]),
    }


def print_table(rows: list[dict], columns: list[str]) -> None:
    def fmt(x):
        if isinstance(x, float):
            return f"{x:,.3f}" if abs(x) < 100 else f"{x:,.0f}"
        return str(x)

    print("| " + " | ".join(columns) + " |")
    print("|" + "---|" * len(columns))
    for r in rows:
        print("| " + " | ".join(fmt(r.get(c, "")) for c in columns) + " |")
