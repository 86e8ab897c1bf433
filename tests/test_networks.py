"""The networks' initialisation: the orthogonal init matches JAX's and is safe under vmap."""

import jax
import numpy as np
import pytest

from rlbench.core.networks import MLP, TwinQ, orthogonal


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


def test_layer_norm_critics_match_a_numpy_forward_pass():
    """With ``layer_norm`` each critic's hidden pre-activations are normalised over the layer
    (flax's epsilon 1e-6), scaled and shifted before the ReLU; the output layer is plain."""
    rng = np.random.default_rng(0)
    obs, act = rng.normal(size=(7, 5)), rng.normal(size=(7, 2))
    q = TwinQ((16, 8), layer_norm=True)
    p = q.init(jax.random.PRNGKey(3), obs, act)
    mlp = {
        k: jax.tree.map(lambda x: np.asarray(x, np.float64), v)
        for k, v in p["params"]["VmapMLP_0"].items()
    }
    mlp["LayerNorm_0"]["scale"] = rng.uniform(0.5, 2.0, size=(2, 16))  # not the identity
    mlp["LayerNorm_1"]["bias"] = rng.normal(size=(2, 8))
    p = {"params": {"VmapMLP_0": mlp}}
    x = np.concatenate([obs, act], axis=-1)
    want = []
    for c in range(2):
        h = x
        for i in range(2):
            h = h @ mlp[f"Dense_{i}"]["kernel"][c] + mlp[f"Dense_{i}"]["bias"][c]
            h = (h - h.mean(-1, keepdims=True)) / np.sqrt(h.var(-1, keepdims=True) + 1e-6)
            h = np.maximum(
                h * mlp[f"LayerNorm_{i}"]["scale"][c] + mlp[f"LayerNorm_{i}"]["bias"][c], 0
            )
        want.append((h @ mlp["Dense_2"]["kernel"][c] + mlp["Dense_2"]["bias"][c])[:, 0])
    got = np.asarray(q.apply(jax.tree.map(lambda a: np.asarray(a, np.float32), p), obs, act))
    np.testing.assert_allclose(got, np.stack(want), rtol=1e-4, atol=1e-4)
    plain = TwinQ((16, 8)).init(jax.random.PRNGKey(3), obs, act)
    assert "LayerNorm_0" not in plain["params"]["VmapMLP_0"]


def _qr_calls(fn, *args) -> list[tuple[int, ...]]:
    """The operand shapes of every LAPACK QR the compiled program of ``fn`` calls on the CPU."""
    import re

    text = jax.jit(fn).lower(*args).as_text()
    return [
        tuple(int(d) for d in m.group(1).split("x")[:-1])
        for m in re.finditer(r"custom_call @lapack_\w*geqrf\w*\(.*?: \(tensor<([0-9x]+)f32>", text)
    ]


def test_vmapped_init_runs_each_qr_on_one_matrix():
    """The guard against jaxlib 0.10's CPU deadlock: under vmap (seeds, and the twin critics'
    ensemble) every QR of the orthogonal initialiser is a single matrix, never a batch, so
    LAPACK never splits work over the thread pool it waits from (docs/performance.md). Checked
    in the compiled program, not with a deadline that a loaded machine could trip; JAX's own
    initialiser, batched, is the contrast."""
    net, q = MLP((256, 256), 12), TwinQ((256, 256))
    keys = jax.random.split(jax.random.PRNGKey(0), 5)
    init = jax.vmap(lambda k: (net.init(k, np.zeros(17)), q.init(k, np.zeros(17), np.zeros(6))))
    shapes = _qr_calls(init, keys)
    assert shapes and all(len(s) == 2 for s in shapes), shapes
    batched = _qr_calls(jax.vmap(lambda k: jax.nn.initializers.orthogonal()(k, (256, 256))), keys)
    assert batched == [(5, 256, 256)]


def test_the_sac_option_puts_layer_norm_in_both_critics_and_not_the_actor():
    from rlbench.algos.sac import SACConfig
    from rlbench.algos.sac import learner as sac_learner

    obs, act = np.zeros((3, 5)), np.zeros((3, 2))
    cfg = SACConfig(critic_layer_norm=True, critic_hidden=(16,), actor_hidden=(16,))
    actor, critic = sac_learner.networks(cfg, 2)
    mlp = critic.init(jax.random.PRNGKey(0), obs, act)["params"]["VmapMLP_0"]
    assert mlp["LayerNorm_0"]["scale"].shape == (2, 16)  # one per critic
    assert "LayerNorm_0" not in actor.init(jax.random.PRNGKey(0), obs)["params"]["MLP_0"]
