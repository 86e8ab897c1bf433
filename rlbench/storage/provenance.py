"""What every results file records about where and with what it was made: library versions, the
commit, the device, the date and the command."""

from __future__ import annotations

import functools
import os
import platform
import subprocess
import sys
from datetime import UTC, datetime

PACKAGES = ("jax", "jaxlib", "brax", "mujoco", "mujoco-mjx", "flax", "optax", "gymnasium")


def versions() -> dict:
    """Python's and the numerically relevant packages' versions (None where not installed)."""
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": sys.version.split()[0]}
    for pkg in PACKAGES:
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = None
    return out


@functools.cache
def git_revision() -> str:
    """The checkout's commit when this process first asked (entry points ask at start-up, so a
    record names the code it imported, not a commit made while it ran); ``RLBENCH_GIT_REVISION``
    wins (a copied checkout, such as a GPU host's, can carry a stale ``.git``). "unknown" outside
    a checkout (an installed wheel)."""
    if os.environ.get("RLBENCH_GIT_REVISION"):
        return os.environ["RLBENCH_GIT_REVISION"]
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=os.path.dirname(os.path.abspath(__file__)),
            capture_output=True,
            text=True,
            timeout=5,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else "unknown"


def now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def device_summary() -> dict:
    import jax

    d = jax.devices()[0]
    return {
        "platform": d.platform,
        "device_kind": d.device_kind,
        "device_count": jax.device_count(),
        "process_count": jax.process_count(),
    }


def environment_record(argv) -> dict:
    """The header of a benchmark's results JSON."""
    import jax

    d = jax.devices()[0]
    return {
        "device": d.device_kind,
        "platform": d.platform,
        "device_count": jax.device_count(),
        "jax_version": jax.__version__,
        "versions": versions(),
        "host": platform.node(),
        "cpu_count": os.cpu_count(),
        "matmul_precision": str(jax.config.jax_default_matmul_precision),
        "xla_flags": os.environ.get("XLA_FLAGS", ""),
        "date": now(),
        "git_revision": git_revision(),
        "command": " ".join(["python", *argv]),
    }
