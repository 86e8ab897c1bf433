import os
import shutil
import tempfile

# Tests run on the CPU with small batches; keep XLA from grabbing every core's worth of threads.
os.environ.setdefault("JAX_PLATFORMS", "cpu")
os.environ.setdefault("MUJOCO_GL", "osmesa")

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
