"""A guard against a CPU deadlock in jaxlib 0.10's batched LAPACK kernels.

MJX factors the mass matrix and the Newton solver's Hessian with ``jax.scipy.linalg.cho_factor``
and solves with ``cho_solve``, batched over environments and seeds. On the CPU, jaxlib 0.10.x
lowers a batched Cholesky (``potrf``) and triangular solve (``trsm``) to FFI kernels which, once
the batch holds more than 200,000 estimated FLOPs, split it into tasks on XLA's intra-op thread
pool and wait for them from a thread of that same pool. When two such kernels run at once and the
pool has two threads (this project's CI machine and its 2-core development machine), both
threads wait and nothing runs: the program hangs with the CPU idle. Seen here with the tuned PPO
preset (2,048 HalfCheetah environments) on JAX 0.10.2: gdb shows both pool threads in
``BlockingCounter::Wait <- ParallelBatchMap <- CholeskyFactorization <- lapack_spotrf_ffi``.
jaxlib 0.11.1 and later run the batch inline; Python 3.11 cannot install them.

``install()`` lowers exactly those batches that would be split (the same FLOP estimate as
jaxlib's: n^3/3 per Cholesky, m*n*k per triangular solve) to XLA's own ``cholesky`` and
``triangular_solve`` HLO ops, which XLA expands into plain loops with no custom call. Smaller
batches, such as the study presets' one environment per seed, keep the LAPACK kernels and their
numbers. Only for jaxlib older than 0.11.1 and only on the CPU; ``RLBENCH_CPU_LAPACK=1``
turns the guard off.
"""

from __future__ import annotations

import math
import os
import re
import warnings

FIXED_IN = (0, 11, 1)
_installed = False


def _version(text: str) -> tuple[int, ...]:
    """'0.10.2' -> (0, 10, 2); '0.11.1rc1' -> (0, 11, 1); the leading numeric fields only."""
    return tuple(int(n) for n in re.findall(r"\d+", re.match(r"[\d.]*", text).group())[:3])


def needed(jaxlib_version: str | None = None) -> bool:
    """Whether this jaxlib has the deadlocking kernel (and the user did not opt out)."""
    if os.environ.get("RLBENCH_CPU_LAPACK") == "1":
        return False
    return _version(jaxlib_version or _jaxlib_version()) < FIXED_IN


def _jaxlib_version() -> str:
    import jaxlib

    return jaxlib.__version__


LAPACK_MIN_SPLIT_FLOPS = 200_000  # jaxlib's kMinWorkPerTask: smaller batches run inline


def cholesky_flops(shape: tuple[int, ...]) -> int:
    """jaxlib's estimate for a batch of Cholesky factorisations, shape [..., n, n]."""
    n = shape[-1]
    return math.prod(shape[:-2]) * (n * n * n // 3)


def triangular_solve_flops(b_shape: tuple[int, ...], left_side: bool) -> int:
    """jaxlib's estimate for a batch of triangular solves with right-hand sides [..., m, k]."""
    m, k = b_shape[-2], b_shape[-1]
    return math.prod(b_shape[:-2]) * m * k * (m if left_side else k)


def _either(lapack_rule, hlo_rule, flops):
    def rule(ctx, *args, **params):
        split = flops(ctx, **params) >= LAPACK_MIN_SPLIT_FLOPS
        return (hlo_rule if split else lapack_rule)(ctx, *args, **params)

    return rule


def install() -> bool:
    """Register the guarded CPU lowerings if ``needed()``; -> whether the guard is active.

    Idempotent; affects programs lowered after the call (rlbench calls it when it builds an env).
    """
    global _installed
    if _installed or not needed():
        return _installed
    from jax._src.interpreters import mlir
    from jax._src.lax import linalg

    rules = (
        "_cholesky_cpu_lowering",
        "_cholesky_lowering",
        "_triangular_solve_cpu_lower",
        "_triangular_solve_lowering",
    )
    missing = [name for name in rules if not hasattr(linalg, name)]
    if missing:  # a jaxlib this guard was not written against: leave JAX as it is, say so
        warnings.warn(
            f"rlbench: jaxlib {_jaxlib_version()} lacks {missing}; the CPU LAPACK deadlock guard "
            "is not installed (docs/performance.md, CPU hangs guarded)",
            stacklevel=2,
        )
        return False
    chol_cpu, chol_generic, solve_cpu, solve_generic = (getattr(linalg, name) for name in rules)
    cholesky = _either(
        chol_cpu, chol_generic, lambda ctx, **_: cholesky_flops(ctx.avals_in[0].shape)
    )
    solve = _either(
        solve_cpu,
        solve_generic,
        lambda ctx, left_side, **_: triangular_solve_flops(ctx.avals_in[1].shape, left_side),
    )
    mlir.register_lowering(linalg.cholesky_p, cholesky, platform="cpu")
    mlir.register_lowering(linalg.triangular_solve_p, solve, platform="cpu")
    _installed = True
    return True
