"""PPO and SAC on the point-mass probe: seeds batch exactly, runs repeat exactly, and they learn."""

import jax
import numpy as np
import pytest

from rlbench.algos import ppo, sac
from rlbench.config import PPOConfig, SACConfig
from rlbench.envs import TrainEnv
from rlbench.envs.probe import PointMass
from rlbench.parallel import over_seeds, seed_keys

ENV = TrainEnv(PointMass(), episode_length=50)

PPO_CFG = PPOConfig(
    total_steps=16_000,
    num_envs=4,
    rollout_steps=100,
    num_minibatches=4,
    num_epochs=4,
    learning_rate=1e-3,
    eval_every=5,
    eval_episodes=4,
)
SAC_CFG = SACConfig(
    total_steps=5_000,
    num_envs=2,
    batch_size=64,
    buffer_size=10_000,
    warmup_steps=500,
    log_every=250,
    eval_every=4,
    eval_episodes=4,
    actor_hidden=(32, 32),
    critic_hidden=(32, 32),
    learning_rate=1e-3,
)

CASES = {
    "ppo": (ppo, PPO_CFG),
    "ppo_base": (ppo, PPOConfig(**{**PPO_CFG.__dict__, "variant": "base", "num_minibatches": 1})),
    "sac": (sac, SAC_CFG),
}


@pytest.fixture(scope="module", params=list(CASES))
def trained(request):
    mod, cfg = CASES[request.param]
    train = mod.make_train(cfg, ENV)
    keys = seed_keys(0, 3)
    batched = jax.jit(over_seeds(train))(keys)
    return request.param, train, keys, batched


def test_vmap_matches_single_seed_runs(trained):
    name, train, keys, (_, metrics) = trained
    # A vmapped matmul may sum in another order than the unbatched one (last-bit float32
    # differences); PPO's 16 updates keep that below 2e-5, SAC's ~4500 feedback-coupled updates
    # amplify it to ~3e-4 by the end. A real coupling between seeds errs by O(1).
    rtol = 1e-3 if name == "sac" else 2e-5
    single = jax.jit(train)
    for i in range(keys.shape[0]):
        _, m_i = single(keys[i])
        for k in ("return_mean", "policy_loss", "critic_loss", "eval_return", "env_steps"):
            if k in m_i:
                np.testing.assert_allclose(
                    metrics[k][i], m_i[k], rtol=rtol, atol=1e-5, err_msg=f"{k} seed {i}"
                )


def test_same_key_same_metrics(trained):
    _, train, keys, (_, metrics) = trained
    _, again = jax.jit(over_seeds(train))(keys)
    for k in metrics:
        np.testing.assert_array_equal(np.asarray(metrics[k]), np.asarray(again[k]), err_msg=k)


def test_seeds_differ(trained):
    _, _, _, (_, metrics) = trained
    r = np.asarray(metrics["return_mean"])
    assert not np.allclose(r[0], r[1], equal_nan=True)


def test_learns_on_probe_task(trained):
    name, _, _, (_, m) = trained
    r = np.asarray(m["return_mean"])
    first = np.nanmean(r[:, :2])
    last = np.nanmean(r[:, -3:])
    # random behaviour scores ~20 of a possible 50 here; a learned policy holds ~48
    assert last > first + 10, (name, first, last)
    assert np.nanmean(np.asarray(m["eval_return"])[:, -1]) > 40, name


def test_metrics_have_seed_and_iteration_axes(trained):
    name, _, keys, (_, m) = trained
    cfg = CASES[name][1]
    for k, v in m.items():
        assert v.shape == (keys.shape[0], cfg.num_iterations), k
    steps = np.asarray(m["env_steps"])[0]
    np.testing.assert_array_equal(np.diff(steps), cfg.steps_per_iteration)
    assert not np.asarray(m["diverged"]).any()


def test_one_diverging_seed_leaves_the_others_bit_identical():
    chunk = jax.jit(over_seeds(ppo.make_chunk(PPO_CFG, ENV, 4)))
    init = jax.jit(over_seeds(lambda k: ppo.init(PPO_CFG, ENV, k)))
    state = init(seed_keys(0, 3))
    _, clean = chunk(state, 0)
    poisoned_params = jax.tree.map(lambda x: x.at[1].set(np.nan), state.params)
    _, dirty = chunk(state.replace(params=poisoned_params), 0)
    assert (
        np.asarray(dirty["diverged"])[1].all() and not np.asarray(dirty["diverged"])[[0, 2]].any()
    )
    for k in clean:
        np.testing.assert_array_equal(
            np.asarray(clean[k])[[0, 2]], np.asarray(dirty[k])[[0, 2]], err_msg=k
        )
