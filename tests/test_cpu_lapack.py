"""The guard against jaxlib 0.10's CPU LAPACK deadlock (rlbench/envs/cpu_lapack.py)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from rlbench.envs import cpu_lapack


def test_jaxlib_versions_that_need_the_guard(monkeypatch):
    monkeypatch.delenv("RLBENCH_CPU_LAPACK", raising=False)
    assert cpu_lapack.needed("0.10.2")
    assert cpu_lapack.needed("0.9.2")
    assert not cpu_lapack.needed("0.11.1")
    assert not cpu_lapack.needed("0.11.2")
    assert not cpu_lapack.needed("0.12.0.1")
    assert not cpu_lapack.needed("0.11.1rc1")
    monkeypatch.setenv("RLBENCH_CPU_LAPACK", "1")
    assert not cpu_lapack.needed("0.10.2")


def test_flop_estimates_match_jaxlibs():
    # HalfCheetah's 9x9 mass matrix: 9^3 // 3 = 243 per matrix
    assert cpu_lapack.cholesky_flops((2048, 9, 9)) == 2048 * 243
    assert cpu_lapack.cholesky_flops((5, 1, 6, 6)) == 5 * 72
    # right-hand sides [..., m, k]: m * k * m on the left, m * k * k on the right
    assert cpu_lapack.triangular_solve_flops((4, 9, 1), left_side=True) == 4 * 81
    assert cpu_lapack.triangular_solve_flops((4, 9, 3), left_side=False) == 4 * 9 * 3 * 3
    # the tuned presets' 2,048 HalfCheetah environments split; the study's 5 seeds x 1 do not
    assert cpu_lapack.cholesky_flops((2048, 9, 9)) >= cpu_lapack.LAPACK_MIN_SPLIT_FLOPS
    assert cpu_lapack.cholesky_flops((5, 9, 9)) < cpu_lapack.LAPACK_MIN_SPLIT_FLOPS


def _spd(batch: int, n: int) -> np.ndarray:
    a = np.random.default_rng(batch).normal(size=(batch, n, n)).astype(np.float32)
    return a @ a.transpose(0, 2, 1) + n * np.eye(n, dtype=np.float32)


def _solve(m):
    return jax.scipy.linalg.cho_solve(
        jax.scipy.linalg.cho_factor(m), jnp.ones(m.shape[:-1])[..., None]
    )


@pytest.mark.skipif(jax.default_backend() != "cpu", reason="the guard is for the CPU")
def test_large_batches_avoid_the_lapack_kernels_and_agree_with_numpy():
    if not cpu_lapack.install():
        pytest.skip("this jaxlib runs LAPACK batches inline; no guard is installed")
    big, small = _spd(4096, 9), _spd(16, 9)
    big_hlo = jax.jit(_solve).lower(big).as_text()
    small_hlo = jax.jit(_solve).lower(small).as_text()
    assert "potrf" not in big_hlo and "stablehlo.cholesky" in big_hlo
    assert "trsm" not in big_hlo and "triangular_solve" in big_hlo
    assert "potrf" in small_hlo and "trsm" in small_hlo  # small batches keep LAPACK
    for m in (big, small):
        ref = np.linalg.solve(m.astype(np.float64), np.ones(m.shape[:-1] + (1,)))
        np.testing.assert_allclose(np.asarray(jax.jit(_solve)(m)), ref, rtol=1e-4, atol=1e-6)


def test_an_unknown_jax_layout_leaves_jax_alone_and_says_so(monkeypatch):
    from jax._src.lax import linalg

    monkeypatch.setattr(cpu_lapack, "_installed", False)
    monkeypatch.setattr(cpu_lapack, "needed", lambda: True)
    monkeypatch.delattr(linalg, "_triangular_solve_cpu_lower")
    with pytest.warns(UserWarning, match="_triangular_solve_cpu_lower"):
        assert cpu_lapack.install() is False
    assert cpu_lapack._installed is False
