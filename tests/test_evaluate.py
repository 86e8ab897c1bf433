"""Scoring saved policies: the policy file, MJX returns, and Gymnasium's own Hopper-v4."""

import os

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from rlbench import envs, evaluate, results
from rlbench.algos import ppo
from rlbench.config import EnvConfig, PPOConfig, RunConfig
from rlbench.parallel import over_seeds, seed_keys
from rlbench.run import config_yaml

pytest.importorskip("gymnasium")


@pytest.fixture(scope="module")
def hopper_run(tmp_path_factory):
    """A run directory holding only config.yaml and policy.msgpack (no checkpoint), with a
    non-trivial policy: random weights and observation statistics far from identity, so that a
    policy applied without its normalisation would act differently."""
    run_dir = str(tmp_path_factory.mktemp("hopper_run"))
    run_cfg = RunConfig(algo="ppo", seeds=2, env=EnvConfig(name="hopper"))
    cfg = PPOConfig(
        total_steps=2048, num_envs=1, rollout_steps=2048, normalize_obs=True, actor_hidden=(8,)
    )
    results.atomic_write(os.path.join(run_dir, "config.yaml"), config_yaml(run_cfg, cfg))
    env = envs.TrainEnv(envs.make("hopper"), 1000)
    state = jax.jit(over_seeds(lambda k: ppo.init(cfg, env, k)))(seed_keys(0, 2))
    policy = ppo.policy_of(state)
    # larger weights than the init's: actions of a few tenths, so the hopper acts for a while
    # before it falls (returns of tens, not of one or two steps)
    scale = lambda x: 5.0 * x if x.ndim >= 2 else x  # noqa: E731
    policy["actor"] = jax.tree.map(scale, policy["actor"])
    stats = policy["obs_stats"].replace(
        mean=jnp.full_like(policy["obs_stats"].mean, 0.05),
        var=jnp.full_like(policy["obs_stats"].var, 4.0),
    )
    policy["obs_stats"] = stats
    results.write_policy(run_dir, policy)
    return run_dir, cfg, policy


def test_policy_file_round_trips(hopper_run):
    run_dir, _, policy = hopper_run
    _, _, _, loaded = evaluate.load_run(run_dir)
    for a, b in zip(jax.tree.leaves(policy), jax.tree.leaves(loaded), strict=True):
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))


def test_gymnasium_scores_agree_with_mjx(hopper_run):
    run_dir = hopper_run[0]
    mjx = evaluate.mjx_returns(run_dir, episodes=4)
    gym_ = evaluate.gymnasium_returns(run_dir, episodes=4)
    assert mjx.shape == gym_.shape == (2, 4)
    # the same deterministic policy in the same physics from nearby random starts
    report = evaluate.compare(mjx, gym_)
    assert mjx.mean() > 10, mjx  # episodes long enough for the comparison to mean something
    assert all(report["within_tolerance_per_seed"]), report
    # and the two seeds' policies really differ (each seed's own parameters were used)
    assert not np.isclose(mjx[0].mean(), mjx[1].mean())


def test_normalisation_is_part_of_the_policy(hopper_run):
    run_dir, cfg, policy = hopper_run
    obs = jnp.linspace(-1, 1, 11)[None]
    one = jax.tree.map(lambda x: x[0], policy)
    with_stats = ppo.act_policy(cfg, 3, one, obs)
    plain = ppo.act_policy(cfg.__class__(**{**cfg.__dict__, "normalize_obs": False}), 3, one, obs)
    assert not np.allclose(with_stats, plain)


def test_cli_writes_the_comparison(hopper_run, capsys):
    run_dir = hopper_run[0]
    evaluate.main([run_dir, "--gymnasium", "--episodes", "2"])
    out = capsys.readouterr().out
    assert "| seed | MJX | Gymnasium |" in out
    report = results.read_json(os.path.join(run_dir, "gymnasium_eval.json"))
    assert len(report["gymnasium_returns"]) == 2 and len(report["gymnasium_returns"][0]) == 2


def test_no_gymnasium_counterpart_is_refused_before_work(tmp_path):
    run_cfg = RunConfig(algo="ppo", seeds=1, env=EnvConfig(name="pointmass"))
    results.atomic_write(
        os.path.join(tmp_path, "config.yaml"), config_yaml(run_cfg, PPOConfig(total_steps=2048))
    )
    with pytest.raises(SystemExit):
        evaluate.main([str(tmp_path), "--gymnasium"])
