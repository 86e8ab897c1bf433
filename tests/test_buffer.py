import jax
import jax.numpy as jnp
import numpy as np

from rlbench.core.buffer import init_buffer, insert, sample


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


def _n_step_reference(rewards, terminated, ended, next_obs, start, env, n, gamma):
    """n-step transition from row ``start`` of environment ``env``, by a plain loop."""
    total, k = 0.0, 0
    while True:
        total += gamma**k * rewards[start + k, env]
        if ended[start + k, env] or k == n - 1:
            break
        k += 1
    steps = k + 1
    return total, next_obs[start + k, env], terminated[start + k, env], gamma**steps


def test_n_step_transitions_match_a_loop_through_episode_ends_and_the_wraparound():
    """Every sampled n-step transition (3 steps, 4 environments, a buffer of 7 rows written 11
    times so that it has wrapped) equals a plain loop over the rows in the order they were
    written: rewards summed with gamma**k until n steps or the step where the episode ended
    (terminated or truncated), next_obs and terminated of that step, discount gamma**steps."""
    from rlbench.core.buffer import n_step_batch, n_step_indices, unpack

    rng = np.random.default_rng(0)
    rows, envs, n, gamma, written = 7, 4, 3, 0.9, 11
    reward = rng.normal(size=(written, envs)).astype(np.float32)
    terminated = (rng.random((written, envs)) < 0.2).astype(np.float32)
    truncated = ((rng.random((written, envs)) < 0.2) * (1 - terminated)).astype(np.float32)
    ended = np.maximum(terminated, truncated)
    next_obs = rng.normal(size=(written, envs, 2)).astype(np.float32)
    buf = None
    for t in range(written):
        row = {
            "obs": jnp.full((envs, 2), float(t)),
            "action": jnp.full((envs, 1), float(t)),
            "reward": jnp.asarray(reward[t]),
            "next_obs": jnp.asarray(next_obs[t]),
            "terminated": jnp.asarray(terminated[t]),
            "ended": jnp.asarray(ended[t]),
        }
        buf = insert(init_buffer(rows, row) if buf is None else buf, row)
    idx_rows, idx_envs = n_step_indices(buf, jax.random.key(1), 400, n)
    seq = unpack(buf.layout, buf.storage[idx_rows, idx_envs[:, None]])
    got = jax.tree.map(np.asarray, n_step_batch(seq, gamma))
    starts = got["obs"][:, 0].astype(int)  # the row's write time, stored in obs
    assert set(starts.tolist()) == set(range(written - rows, written - n + 1))  # written, whole
    for i, (t, e) in enumerate(zip(starts, np.asarray(idx_envs), strict=True)):
        ret, nobs, term, disc = _n_step_reference(
            reward, terminated, ended, next_obs, t, e, n, gamma
        )
        np.testing.assert_allclose(got["reward"][i], ret, rtol=1e-6, atol=1e-6)
        np.testing.assert_array_equal(got["next_obs"][i], nobs)
        assert got["terminated"][i] == term and np.isclose(got["discount"][i], disc)
        assert got["action"][i, 0] == t


def test_one_step_n_step_batch_is_the_plain_transition():
    """n = 1: the reward as stored, the row's own next_obs and terminated, discount gamma."""
    from rlbench.core.buffer import n_step_batch

    seq = {
        "obs": jnp.ones((5, 1, 2)),
        "action": jnp.ones((5, 1, 1)),
        "reward": jnp.arange(5.0)[:, None],
        "next_obs": jnp.arange(10.0).reshape(5, 1, 2),
        "terminated": jnp.array([[0.0], [1.0], [0.0], [1.0], [0.0]]),
        "ended": jnp.array([[0.0], [1.0], [1.0], [1.0], [0.0]]),
    }
    out = n_step_batch(seq, 0.99)
    np.testing.assert_array_equal(out["reward"], jnp.arange(5.0))
    np.testing.assert_array_equal(out["next_obs"], seq["next_obs"][:, 0])
    np.testing.assert_array_equal(out["terminated"], seq["terminated"][:, 0])
    np.testing.assert_allclose(out["discount"], 0.99)
