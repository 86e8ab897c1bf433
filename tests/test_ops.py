"""The small pure functions against NumPy loops and hand-computed values."""

import distrax
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from rlbench.algos.sac.learner import alpha_loss, policy_distribution
from rlbench.core import ops


def numpy_gae(r, v, nv, term, trunc, gamma, lam):
    T, B = r.shape
    adv = np.zeros((T, B))
    for b in range(B):
        nxt = 0.0
        for t in reversed(range(T)):
            delta = r[t, b] + gamma * (1 - term[t, b]) * nv[t, b] - v[t, b]
            done = term[t, b] or trunc[t, b]
            nxt = delta + gamma * lam * (0.0 if done else 1.0) * nxt
            adv[t, b] = nxt
    return adv


def numpy_returns(r, nv, term, trunc, gamma):
    T, B = r.shape
    out = np.zeros((T, B))
    for b in range(B):
        ret = 0.0
        for t in reversed(range(T)):
            if term[t, b]:
                ret = r[t, b]
            elif trunc[t, b] or t == T - 1:
                ret = r[t, b] + gamma * nv[t, b]
            else:
                ret = r[t, b] + gamma * ret
            out[t, b] = ret
    return out


def random_rollout(seed, T=37, B=5):
    rng = np.random.default_rng(seed)
    r, v, nv = (rng.normal(size=(T, B)) for _ in range(3))
    term = (rng.random((T, B)) < 0.1).astype(np.float64)
    trunc = ((rng.random((T, B)) < 0.1) & (term == 0)).astype(np.float64)
    return r, v, nv, term, trunc


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("lam", [0.0, 0.95, 1.0])
def test_gae_matches_numpy_loop(seed, lam):
    r, v, nv, term, trunc = random_rollout(seed)
    adv, targets = ops.gae(*map(jnp.asarray, (r, v, nv, term, trunc)), 0.99, lam)
    expected = numpy_gae(r, v, nv, term, trunc, 0.99, lam)
    np.testing.assert_allclose(adv, expected, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(targets, expected + v, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("seed", [0, 1])
def test_returns_to_go_match_numpy_and_gae_at_lambda_one(seed):
    r, v, nv, term, trunc = random_rollout(seed)
    rets = ops.returns_to_go(*map(jnp.asarray, (r, nv, term, trunc)), 0.9)
    np.testing.assert_allclose(rets, numpy_returns(r, nv, term, trunc, 0.9), rtol=1e-5, atol=1e-5)
    # GAE(1) telescopes to returns-to-go when V(s'_t) is V(s_{t+1}) inside an episode
    nv = nv.copy()
    inside = (term[:-1] == 0) & (trunc[:-1] == 0)
    nv[:-1][inside] = v[1:][inside]
    rets = ops.returns_to_go(*map(jnp.asarray, (r, nv, term, trunc)), 0.9)
    _, targets = ops.gae(*map(jnp.asarray, (r, v, nv, term, trunc)), 0.9, 1.0)
    np.testing.assert_allclose(rets, targets, rtol=1e-4, atol=1e-4)


def test_truncation_bootstraps_and_termination_does_not():
    r = jnp.array([[1.0], [1.0]])
    nv = jnp.array([[10.0], [10.0]])
    zero = jnp.zeros((2, 1))
    cut = jnp.array([[1.0], [0.0]])
    # truncated after step 0: R_0 = 1 + 0.5 * V(s'_0) = 6; terminated: R_0 = 1
    assert float(ops.returns_to_go(r, nv, zero, cut, 0.5)[0, 0]) == pytest.approx(6.0)
    assert float(ops.returns_to_go(r, nv, cut, zero, 0.5)[0, 0]) == pytest.approx(1.0)


def test_clipped_surrogate_values_by_hand():
    old = jnp.zeros(4)
    logp = jnp.log(jnp.array([1.5, 0.5, 1.1, 0.7]))
    adv = jnp.array([2.0, 1.0, -1.0, -3.0])
    loss, frac = ops.clipped_surrogate(logp, old, adv, 0.2)
    # min(r A, clip(r) A): 1.5*2 vs 1.2*2 -> 2.4; 0.5 vs 0.8 -> 0.5; -1.1 vs -1.1; -2.1 vs -2.4 -> -2.4
    assert float(loss) == pytest.approx(-(2.4 + 0.5 - 1.1 - 2.4) / 4, rel=1e-6)
    assert float(frac) == pytest.approx(3 / 4)


def test_clipped_surrogate_gradient_is_zero_where_the_clip_binds():
    adv = jnp.array([1.0, 1.0, -1.0, -1.0])
    old = jnp.zeros(4)
    # ratios: 1.5 (A>0, above 1+eps: binds), 0.5 (A>0, below: does not bind),
    #         0.5 (A<0, below 1-eps: binds), 1.5 (A<0, above: does not bind)
    logp = jnp.log(jnp.array([1.5, 0.5, 0.5, 1.5]))
    grad = jax.grad(lambda lp: ops.clipped_surrogate(lp, old, adv, 0.2)[0])(logp)
    ratio = np.array([1.5, 0.5, 0.5, 1.5])
    expected = -np.array([0.0, ratio[1] * 1.0, 0.0, ratio[3] * -1.0]) / 4
    np.testing.assert_allclose(grad, expected, rtol=1e-6)


def test_approx_kl_and_explained_variance():
    assert float(ops.approx_kl(jnp.zeros(3), jnp.zeros(3))) == 0.0
    lp, old = jnp.array([0.1, -0.2]), jnp.zeros(2)
    expected = np.mean(np.exp([0.1, -0.2]) - 1 - np.array([0.1, -0.2]))
    assert float(ops.approx_kl(lp, old)) == pytest.approx(expected, rel=1e-5)
    y = jnp.array([1.0, 2.0, 3.0, 4.0])
    assert float(ops.explained_variance(y, y)) == pytest.approx(1.0)
    assert float(ops.explained_variance(jnp.full(4, 2.5), y)) == pytest.approx(0.0, abs=1e-6)


def test_soft_update():
    target = {"w": jnp.array([0.0, 10.0])}
    online = {"w": jnp.array([1.0, 20.0])}
    np.testing.assert_allclose(ops.soft_update(target, online, 0.0)["w"], target["w"])
    np.testing.assert_allclose(ops.soft_update(target, online, 1.0)["w"], online["w"])
    np.testing.assert_allclose(ops.soft_update(target, online, 0.25)["w"], [0.25, 12.5])
    # closed form after n steps toward a fixed online value: online + (1 - tau)^n (target - online)
    t = target
    for _ in range(5):
        t = ops.soft_update(t, online, 0.1)
    np.testing.assert_allclose(
        t["w"], np.array([1.0, 20.0]) + 0.9**5 * np.array([-1.0, -10.0]), rtol=1e-5
    )


def test_tanh_gaussian_log_prob_against_change_of_variables():
    rng = np.random.default_rng(0)
    mean = rng.normal(size=(6, 3)).astype(np.float32)
    log_std = rng.uniform(-1, 0.5, size=(6, 3)).astype(np.float32)
    action, log_prob = policy_distribution(
        jnp.asarray(mean), jnp.asarray(log_std)
    ).sample_and_log_prob(seed=jax.random.key(0))
    a = np.asarray(action, np.float64)
    u = np.arctanh(a)
    std = np.exp(log_std)
    gauss = -0.5 * ((u - mean) / std) ** 2 - np.log(std) - 0.5 * np.log(2 * np.pi)
    reference = np.sum(gauss - np.log(1 - a**2), axis=-1)
    np.testing.assert_allclose(log_prob, reference, rtol=1e-3, atol=2e-3)
    assert np.all(np.abs(a) < 1)
    assert isinstance(policy_distribution(jnp.zeros(2), jnp.zeros(2)), distrax.Distribution)


def test_critic_target_by_hand_terminated_and_truncated():
    r = jnp.array([1.0, 1.0])
    terminated = jnp.array([1.0, 0.0])  # the second transition was truncated: still bootstrapped
    q1, q2 = jnp.array([5.0, 5.0]), jnp.array([4.0, 6.0])
    logp = jnp.array([-1.0, -2.0])
    y = ops.sac_critic_target(r, terminated, q1, q2, logp, jnp.float32(0.5), 0.9)
    np.testing.assert_allclose(y, [1.0, 1.0 + 0.9 * (5.0 + 0.5 * 2.0)], rtol=1e-6)


def test_temperature_moves_toward_target_entropy():
    target = -3.0
    # entropy above target (log pi = -5 => H = 5 > -3): alpha should fall
    g_high = jax.grad(alpha_loss)(jnp.float32(0.0), jnp.full(8, -5.0), target)
    # entropy below target (log pi = +5 => H = -5 < -3): alpha should rise
    g_low = jax.grad(alpha_loss)(jnp.float32(0.0), jnp.full(8, 5.0), target)
    assert float(g_high) > 0 > float(g_low)  # gradient descent: positive grad lowers log alpha


def test_study_reward_shaping():
    from types import SimpleNamespace

    from rlbench.algos.sac import SACConfig, shaped_reward

    nxt = SimpleNamespace(
        reward=jnp.array([1.0, 1.0]), final_obs=jnp.array([[0.3, 0.0], [-0.1, 0.0]])
    )
    np.testing.assert_allclose(shaped_reward(SACConfig(), nxt), [1.0, 1.0])
    np.testing.assert_allclose(shaped_reward(SACConfig(modified_reward=True), nxt), [2.0, -1.0])
    np.testing.assert_allclose(
        shaped_reward(SACConfig(modified_reward=True, reward_scale=0.5), nxt), [1.0, -0.5]
    )
