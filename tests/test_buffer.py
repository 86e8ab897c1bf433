import jax
import jax.numpy as jnp
import numpy as np

from rlbench.buffer import init_buffer, insert, sample


def _row(value, num_envs=2):
    return {"x": jnp.full((num_envs, 3), value, jnp.float32), "r": jnp.full((num_envs,), value)}


def test_wraparound_overwrites_oldest():
    buf = init_buffer(4, _row(0.0))
    for v in range(1, 7):
        buf = insert(buf, _row(float(v)))
    assert int(buf.size) == 4 and int(buf.position) == 6 % 4
    np.testing.assert_array_equal(np.asarray(buf.data["r"][:, 0]), [5.0, 6.0, 3.0, 4.0])


def test_samples_only_written_rows():
    buf = init_buffer(100, _row(-1.0))
    for v in range(1, 4):
        buf = insert(buf, _row(float(v)))
    batch = sample(buf, jax.random.key(0), 5000)
    values = set(np.unique(np.asarray(batch["r"])).tolist())
    assert values == {1.0, 2.0, 3.0}  # never an empty (zero) row
    np.testing.assert_array_equal(batch["x"][:, 0], batch["r"])


def test_seed_buffers_are_independent_under_vmap():
    bufs = jax.vmap(lambda _: init_buffer(8, _row(0.0)))(jnp.arange(3))
    rows = jax.vmap(lambda s: _row(s))(jnp.arange(3, dtype=jnp.float32) + 1)
    bufs = jax.vmap(insert)(bufs, rows)
    bufs = jax.vmap(insert)(bufs, rows)
    batch = jax.vmap(lambda b, k: sample(b, k, 64))(bufs, jax.random.split(jax.random.key(1), 3))
    for s in range(3):
        assert set(np.unique(np.asarray(batch["r"][s])).tolist()) == {float(s + 1)}


def test_fields_keep_their_shapes_dtypes_and_rows_when_packed():
    """The fields share one float32 array; each comes back whole, in its own dtype, and all
    fields of a sampled transition come from the same environment of the same row."""

    def row(v):
        env = jnp.arange(2)
        return {
            "obs": jnp.stack([jnp.full((2, 2), v * 10.0 + e) for e in range(2)]),  # [2, 2, 2]
            "done": (env + v) % 2 == 0,  # bool [2]
            "step": (v * 10 + env).astype(jnp.int32),  # int32 [2]
        }

    buf = init_buffer(3, row(0))
    assert buf.storage.shape == (3, 2, 4 + 1 + 1) and buf.storage.dtype == jnp.float32
    for v in range(1, 5):  # 4 inserts into 3 rows: row values 4, 2, 3 remain
        buf = insert(buf, row(v))
    batch = sample(buf, jax.random.key(2), 500)
    assert batch["obs"].shape == (500, 2, 2) and batch["obs"].dtype == jnp.float32
    assert batch["done"].dtype == jnp.bool_ and batch["step"].dtype == jnp.int32
    step = np.asarray(batch["step"])
    v, env = step // 10, step % 10
    assert set(v.tolist()) == {2, 3, 4}
    np.testing.assert_array_equal(np.asarray(batch["obs"])[:, 1, 0], v * 10.0 + env)
    np.testing.assert_array_equal(np.asarray(batch["done"]), (env + v) % 2 == 0)
    np.testing.assert_array_equal(np.asarray(buf.data["step"][:, 1]), [41, 21, 31])
