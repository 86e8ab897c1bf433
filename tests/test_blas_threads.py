"""rlbench limits SciPy's OpenBLAS, which jaxlib's CPU LAPACK kernels call, to one thread: with a
thread per core its threads spin beside XLA's pool and a vmapped initialisation stalls for
minutes on a loaded 2-core machine (benchmarks/init_under_load.py measures it). Checked in
the library's own thread count, each case in a fresh interpreter, not with a deadline."""

import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODULE = os.path.join(ROOT, "rlbench", "runtime", "blas_threads.py")

# load rlbench/runtime/blas_threads.py without importing rlbench (whose import applies the limit)
_LOAD = (
    "import importlib.util, json, os\n"
    f"spec = importlib.util.spec_from_file_location('bt', {MODULE!r})\n"
    "bt = importlib.util.module_from_spec(spec); spec.loader.exec_module(bt)\n"
)


def _threads(code: str, **env) -> dict:
    """Run ``code`` (after _LOAD) in a fresh interpreter; it prints a JSON dict."""
    base = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    out = subprocess.run(
        [sys.executable, "-c", _LOAD + code],
        env={**base, "JAX_PLATFORMS": "cpu", **env},
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def default_threads():
    found = _threads("import scipy.linalg\nprint(json.dumps({'n': bt.threads()}))")["n"]
    if found is None:
        pytest.skip("SciPy here bundles no OpenBLAS to inspect")
    if found < 2:
        pytest.skip("OpenBLAS starts one thread here anyway (one core)")
    return found


def test_without_rlbench_openblas_takes_a_thread_per_core(default_threads):
    assert default_threads == min(os.cpu_count(), default_threads) > 1


def test_importing_rlbench_leaves_jaxlibs_lapack_one_thread(default_threads):
    got = _threads(
        "import rlbench, jax, jax.numpy as jnp\n"
        "jax.block_until_ready(jnp.linalg.qr(jnp.ones((8, 8))))\n"  # jaxlib loads SciPy's LAPACK
        "print(json.dumps({'n': bt.threads(), 'env': os.environ.get('OPENBLAS_NUM_THREADS')}))"
    )
    assert got == {"n": 1, "env": "1"}


def test_rlbench_imported_after_scipy_still_sets_one_thread(default_threads):
    got = _threads("import scipy.linalg, rlbench\nprint(json.dumps({'n': bt.threads()}))")
    assert got == {"n": 1}


def test_a_thread_count_the_user_set_is_kept(default_threads):
    got = _threads(
        "import rlbench, scipy.linalg\n"
        "print(json.dumps({'n': bt.threads(), 'env': os.environ.get('OPENBLAS_NUM_THREADS')}))",
        OPENBLAS_NUM_THREADS="2",
    )
    assert got == {"n": 2, "env": "2"}
