"""The GPUs of this host, found without touching them (a parent that only schedules child
processes must not take a CUDA context), and CUDA MPS, under which several processes share a GPU
at once instead of taking turns: six runs of the study's PPO under MPS did 3.6 times the work of
one, while three time-sliced processes did 0.62 times (docs/performance.md, "Several runs on one
GPU"). The MPS daemon is this process's own (its own pipe and log directories), started before
the first child and stopped after the last.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import sys
import tempfile


def gpus() -> list[dict]:
    """[{index, name, memory_mib}] of the visible NVIDIA GPUs, from nvidia-smi; [] where there
    is none, nvidia-smi is missing, or JAX is told to use the CPU (JAX_PLATFORMS=cpu)."""
    if os.environ.get("JAX_PLATFORMS", "").strip().lower() == "cpu":
        return []
    if shutil.which("nvidia-smi") is None:
        return []
    try:
        out = subprocess.run(
            ["nvidia-smi", "--query-gpu=index,name,memory.total", "--format=csv,noheader,nounits"],
            capture_output=True,
            text=True,
            timeout=30,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return []
    found = []
    for line in out.strip().splitlines():
        parts = [p.strip() for p in line.split(",")]
        if len(parts) == 3 and parts[0].isdigit():
            found.append({"index": int(parts[0]), "name": parts[1], "memory_mib": parts[2]})
    visible = os.environ.get("CUDA_VISIBLE_DEVICES")
    if visible is not None:
        chosen = [v.strip() for v in visible.split(",") if v.strip()]
        found = [g for g in found if str(g["index"]) in chosen]
    return found


def slot_env(mps_env: dict | None, at_once: int) -> dict:
    """The environment of one of ``at_once`` processes sharing a GPU: MPS's (where it runs) and,
    unless the user set it, an equal share of the card's memory, 0.9 / at_once."""
    slot = dict(mps_env or {})
    if at_once > 1 and "XLA_PYTHON_CLIENT_MEM_FRACTION" not in os.environ:
        slot["XLA_PYTHON_CLIENT_MEM_FRACTION"] = f"{0.9 / at_once:.3f}"
    return slot


# A CUDA client in a few lines, without JAX: creating a context goes through the MPS server
_CLIENT = (
    "import ctypes, sys; c = ctypes.CDLL('libcuda.so.1'); d = ctypes.c_int(); "
    "x = ctypes.c_void_p(); sys.exit(c.cuInit(0) or c.cuDeviceGet(ctypes.byref(d), 0) or "
    "c.cuCtxCreate_v2(ctypes.byref(x), 0, d) or c.cuCtxDestroy_v2(x))"
)


@contextlib.contextmanager
def shared(say):
    """An MPS control daemon of this process for the block, checked with one CUDA client:
    -> the environment overlay its clients need (its pipe and log directories), or None where
    MPS cannot run here (said in one line: the caller falls back)."""
    control = shutil.which("nvidia-cuda-mps-control")
    if control is None:
        say("CUDA MPS: nvidia-cuda-mps-control is not installed")
        yield None
        return
    root = tempfile.mkdtemp(prefix="rlbench-mps-")
    env = {
        "CUDA_MPS_PIPE_DIRECTORY": os.path.join(root, "pipe"),
        "CUDA_MPS_LOG_DIRECTORY": os.path.join(root, "log"),
    }
    for d in env.values():
        os.makedirs(d)
    full = {**os.environ, **env}
    try:
        started = subprocess.run(
            [control, "-d"], env=full, capture_output=True, text=True, timeout=30
        )
    except (OSError, subprocess.SubprocessError) as e:
        started = subprocess.CompletedProcess([control], 1, "", str(e))
    if started.returncode != 0:
        why = (started.stderr or started.stdout).strip().splitlines()
        say(f"CUDA MPS did not start ({why[0] if why else f'exit {started.returncode}'})")
        shutil.rmtree(root, ignore_errors=True)
        yield None
        return
    try:
        client = subprocess.run(
            [sys.executable, "-c", _CLIENT], env=full, capture_output=True, timeout=60
        ).returncode
    except (OSError, subprocess.SubprocessError):
        client = -1
    try:
        if client != 0:
            say(f"CUDA MPS started but a CUDA client could not use it (status {client})")
        yield env if client == 0 else None
    finally:
        try:
            subprocess.run(
                [control], input="quit\n", env=full, capture_output=True, text=True, timeout=30
            )
        except (OSError, subprocess.SubprocessError):
            pass
        shutil.rmtree(root, ignore_errors=True)
