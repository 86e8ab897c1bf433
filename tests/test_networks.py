"""The networks' initialisation: the orthogonal init matches JAX's and is safe under vmap."""

import os
import subprocess
import sys

import jax
import numpy as np
import pytest

from rlbench.networks import MLP, TwinQ, orthogonal

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.mark.parametrize("shape", [(17, 256), (256, 256), (64, 6), (3, 40)])
def test_orthogonal_matches_jax_and_is_orthogonal(shape):
    key = jax.random.PRNGKey(5)
    mine = np.asarray(orthogonal(2.0)(key, shape))
    ref = np.asarray(jax.nn.initializers.orthogonal(2.0)(key, shape))
    np.testing.assert_allclose(mine, ref, atol=1e-6)
    small = min(shape)
    gram = mine.T @ mine if shape[0] >= shape[1] else mine @ mine.T
    np.testing.assert_allclose(gram, 4.0 * np.eye(small), atol=1e-4)


def test_vmapped_init_equals_one_seed_at_a_time():
    net = MLP((32, 32), 4)
    keys = jax.random.split(jax.random.PRNGKey(0), 3)
    batched = jax.jit(jax.vmap(lambda k: net.init(k, np.zeros(5))))(keys)
    for i in range(3):
        single = net.init(keys[i], np.zeros(5))
        for a, b in zip(jax.tree.leaves(batched), jax.tree.leaves(single), strict=True):
            np.testing.assert_allclose(np.asarray(a)[i], np.asarray(b), atol=1e-6)


def test_twin_q_has_two_independent_critics_and_one_for_the_ablation():
    obs, act = np.zeros((7, 5)), np.zeros((7, 2))
    twin = TwinQ((16,))
    p = twin.init(jax.random.PRNGKey(1), obs, act)
    kernel = p["params"]["VmapMLP_0"]["Dense_0"]["kernel"]
    assert kernel.shape[0] == 2 and not np.allclose(kernel[0], kernel[1])
    assert twin.apply(p, obs, act).shape == (2, 7)
    one = TwinQ((16,), num=1)
    assert one.apply(one.init(jax.random.PRNGKey(1), obs, act), obs, act).shape == (1, 7)


def test_vmapped_init_does_not_deadlock():
    """Regression: a vmapped orthogonal init (a batched LAPACK QR) deadlocked jaxlib's CPU
    thread pool on 2 cores within a few calls. Run it many times in a child with a deadline."""
    code = (
        "import jax, jax.numpy as jnp\n"
        "from rlbench.networks import MLP, TwinQ\n"
        "net, q = MLP((256, 256), 12), TwinQ((256, 256))\n"
        "f = jax.jit(jax.vmap(lambda k: (net.init(k, jnp.zeros(17)),"
        " q.init(k, jnp.zeros(17), jnp.zeros(6)))))\n"
        "keys = jax.random.split(jax.random.PRNGKey(0), 5)\n"
        "for i in range(150):\n"
        "    jax.block_until_ready(f(keys + i))\n"
        "print('done')\n"
    )
    env = {**os.environ, "JAX_PLATFORMS": "cpu", "PYTHONPATH": ROOT}
    try:
        out = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=240
        )
    except subprocess.TimeoutExpired:
        pytest.fail("vmapped initialisation hung (thread-pool deadlock in batched QR)")
    assert out.returncode == 0 and "done" in out.stdout, out.stderr[-2000:]
