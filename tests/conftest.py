import os
import shutil
import tempfile

import pytest

# Tests run on the CPU with small batches; keep XLA from grabbing every core's worth of threads.
# Rendering is rlbench's own choice, as for a user (rlbench.rendering): MUJOCO_GL is not set here.
os.environ.setdefault("JAX_PLATFORMS", "cpu")

# One persistent XLA compilation cache for the whole test session: the pytest-xdist workers and
# every subprocess a test starts (the CLI, the benchmark scripts, the resumed runs) inherit it, so
# a program that several tests compile with the same shapes (a grid run and its resume, the
# sharded runs) compiles once. The process that creates it removes it at the end; a directory
# given from outside is left alone. Results are the same with or without it: XLA keys an entry
# on the program, its compile options and flags, and the backend.
_OWNS_CACHE = "JAX_COMPILATION_CACHE_DIR" not in os.environ
if _OWNS_CACHE:
    os.environ["JAX_COMPILATION_CACHE_DIR"] = tempfile.mkdtemp(prefix="rlbench-test-xla-cache-")
    os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "0.5")


def pytest_unconfigure(config):
    if _OWNS_CACHE:
        shutil.rmtree(os.environ["JAX_COMPILATION_CACHE_DIR"], ignore_errors=True)


_RENDERS: dict = {}


def render_probe() -> dict:
    """What ``rlbench.rendering.probe`` finds on this machine, asked once per test process."""
    if not _RENDERS:
        from rlbench import rendering

        _RENDERS.update(rendering.probe())
    return _RENDERS


@pytest.fixture
def renders():
    """Skips a test that needs pixels where nothing renders here, with the probe's one line."""
    found = render_probe()
    if not found.get("backend"):
        pytest.skip(f"needs pixels: {found['reason']}")
    return found
