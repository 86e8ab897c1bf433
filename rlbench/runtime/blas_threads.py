"""One OpenBLAS thread for the LAPACK kernels that jaxlib calls on the CPU.

jaxlib's CPU LAPACK kernels (QR in the orthogonal initialiser; Cholesky and triangular solves in
MJX's solver, where ``rlbench.envs.cpu_lapack`` keeps them) call SciPy's OpenBLAS. Left alone,
OpenBLAS starts one thread per core, and those threads spin for work beside XLA's own pool: on a
loaded 2-core machine (a CI runner beside other jobs) 100 vmapped initialisations of an actor and
twin critics did not finish in 200 s; with one OpenBLAS thread they took 18 s, per call what a
LAPACK-free program of the same size takes, and on a quiet machine one thread costs nothing
(``benchmarks/init_under_load.py``; docs/performance.md, "CPU hangs guarded").

``limit()`` runs when rlbench is imported: it sets ``OPENBLAS_NUM_THREADS=1`` unless the user
set it, which takes effect because jaxlib loads SciPy's LAPACK on its first call; where SciPy's
OpenBLAS is loaded already, it sets the count in the library too. A value the user set is kept.
"""

from __future__ import annotations

import ctypes
import glob
import os
import sys

VARIABLE = "OPENBLAS_NUM_THREADS"


def _scipy_openblas() -> ctypes.CDLL | None:
    """The OpenBLAS that SciPy's wheel ships (``scipy.libs/libscipy_openblas*.so``), or None
    where SciPy is not installed from a wheel that bundles one."""
    import importlib.util

    spec = importlib.util.find_spec("scipy")
    if spec is None or not spec.submodule_search_locations:
        return None
    site = os.path.dirname(list(spec.submodule_search_locations)[0])
    for path in sorted(glob.glob(os.path.join(site, "scipy.libs", "libscipy_openblas*.so*"))):
        try:
            return ctypes.CDLL(path)
        except OSError:
            continue
    return None


def threads() -> int | None:
    """How many threads SciPy's OpenBLAS uses now (loading it if need be), or None where it is
    not found."""
    lib = _scipy_openblas()
    if lib is None or not hasattr(lib, "scipy_openblas_get_num_threads"):
        return None
    return int(lib.scipy_openblas_get_num_threads())


def limit() -> None:
    """One OpenBLAS thread unless ``OPENBLAS_NUM_THREADS`` says otherwise."""
    if VARIABLE in os.environ:
        return
    os.environ[VARIABLE] = "1"
    if "scipy.linalg" in sys.modules:  # loaded before rlbench: the variable came too late
        lib = _scipy_openblas()
        if lib is not None and hasattr(lib, "scipy_openblas_set_num_threads"):
            lib.scipy_openblas_set_num_threads(1)
