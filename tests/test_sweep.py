"""Hyperparameter values as a batch axis (rlbench.sweep): a swept run's (value, seed) trials are
the separate runs of each value, bit for bit; what cannot be swept is refused in one line."""

import os

import jax
import numpy as np
import pytest

from rlbench import envs
from rlbench.config import algorithms
from rlbench.config import hydra as cli
from rlbench.core.parallel import over_seeds
from rlbench.evaluation.loading import load_run
from rlbench.reporting import report
from rlbench.runtime.console import Console
from rlbench.storage import results
from rlbench.training import driver
from rlbench.training import trials as sweep

pytestmark = pytest.mark.xdist_group("sweep")

SAC_TINY = [
    "algo=sac",
    "env=pointmass",
    "env.episode_length=50",
    "seeds=2",
    "total_steps=800",
    "algo.num_envs=4",
    "algo.log_every=200",
    "algo.warmup_steps=200",
    "algo.batch_size=32",
    "algo.buffer_size=800",
    "algo.eval_every=1",
    "algo.eval_episodes=2",
]
RATES = [1e-4, 3e-4, 1e-3]


def train(tmp_path, name: str, overrides: list[str]) -> str:
    run_cfg, algo_cfg, _ = cli.build(overrides)
    run_dir = str(tmp_path / name)
    os.makedirs(run_dir)
    driver.execute(run_cfg, algo_cfg, run_dir, Console(enabled=False))
    return run_dir


PPO_TINY = [
    "algo=ppo",
    "env=pointmass",
    "env.episode_length=50",
    "seeds=2",
    "total_steps=1024",
    "algo.num_envs=4",
    "algo.rollout_steps=64",
    "algo.num_minibatches=4",
    "algo.eval_every=2",
    "algo.eval_episodes=2",
]


def rates(values) -> str:
    return f"sweep.algo.learning_rate=[{','.join(map(str, values))}]"


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """3-value learning-rate sweeps of tiny PPO and SAC, and runs of one value each (every value
    for PPO, the middle one for SAC)."""
    tmp = tmp_path_factory.mktemp("sweep")
    out = {}
    for name, base in (("ppo", PPO_TINY), ("sac", SAC_TINY)):
        swept = train(tmp, f"{name}_swept", [*base, rates(RATES)])
        chosen = range(3) if name == "ppo" else [1]
        alone = {v: train(tmp, f"{name}_lr{v}", [*base, rates([RATES[v]])]) for v in chosen}
        out[name] = (swept, alone)
    return out


def policy_leaves(run_dir: str) -> list[np.ndarray]:
    return [np.asarray(x) for x in jax.tree.leaves(load_run(run_dir).policy)]


def test_each_value_and_seed_of_a_sweep_is_its_separate_run_bit_for_bit(runs):
    """PPO: every (value, seed) trial's returns, losses and final policy equal the run of that
    value alone, to the bit. explained_variance is left out: a diagnostic whose reduction XLA's
    CPU backend vectorises differently for another batch size (last-bit differences; the
    unswept program shows them too)."""
    swept, alone = runs["ppo"]
    m = results.read_metrics(swept)
    for v, d in alone.items():
        one, rows = results.read_metrics(d), slice(2 * v, 2 * v + 2)
        for k in sorted(set(one) - {"explained_variance", "wall_seconds"}):
            np.testing.assert_array_equal(m[k][rows], one[k], err_msg=f"{k}, value {v}")
        for a, b in zip(policy_leaves(swept), policy_leaves(d), strict=True):
            np.testing.assert_array_equal(a[rows], b)
    # the values differ, so the trials do: the sweep is not one value three times
    assert not np.array_equal(m["policy_loss"][0:2], m["policy_loss"][4:6])


def test_sac_trials_match_their_separate_run_to_float32_rounding(runs):
    """SAC's fused iteration (environment steps, buffer writes, updates) is compiled by XLA's CPU
    backend with batch-size-dependent vectorisation, so a trial and its separate run part in the
    last bits from the first learning iteration (measured: 1e-9 in parameters, 2e-6 in returns
    after two), also without a sweep; a coupling between trials would differ by O(1)."""
    swept, alone = runs["sac"]
    m, one = results.read_metrics(swept), results.read_metrics(alone[1])
    for k in ("eval_return", "return_mean", "critic_loss", "actor_loss", "alpha"):
        np.testing.assert_allclose(m[k][2:4], one[k], rtol=1e-5, atol=1e-6, err_msg=k)
    for a, b in zip(policy_leaves(swept), policy_leaves(alone[1]), strict=True):
        np.testing.assert_allclose(a[2:4], b, rtol=1e-4, atol=1e-6)
    assert not np.allclose(m["critic_loss"][0:2], m["critic_loss"][4:6], rtol=1e-3)


def test_a_swept_run_records_what_each_trial_is_and_reports_per_value(runs, tmp_path):
    swept, _ = runs["sac"]
    s = results.read_summary(swept)
    assert s["trials"] == 6 and s["seeds"] == 2 and len(s["final_return_per_seed"]) == 6
    assert [t["algo.learning_rate"] for t in s["sweep"]["trials"]] == [
        r for r in RATES for _ in "ab"
    ]
    assert [t["seed"] for t in s["sweep"]["trials"]] == [0, 1] * 3
    for v, row in enumerate(s["sweep"]["per_value"]):
        assert row["final_returns"] == s["final_return_per_seed"][2 * v : 2 * v + 2]
    assert "learning_rate:" in open(os.path.join(swept, "config.yaml")).read()
    views = report.load([swept])
    assert [v["values"]["algo.learning_rate"] for v in views] == RATES
    path = report.write_report([swept], str(tmp_path / "rep"))
    text = open(path).read()
    assert "sensitivity_sac_swept.png" in text and "sac_swept[learning_rate=0.0003]" in text
    assert os.path.exists(tmp_path / "rep" / "sensitivity_sac_swept.png")


def test_a_grid_is_every_combination_first_field_slowest():
    run_cfg, _, _ = cli.build(
        [*SAC_TINY, "sweep.algo.gamma=[0.9,0.99]", "sweep.algo.tau=[0.01,0.02,0.05]"]
    )
    assert run_cfg.trials == 2 * 3 * 2
    trials = sweep.trials(run_cfg)
    assert [(t["algo.gamma"], t["algo.tau"], t["seed"]) for t in trials[:4]] == [
        (0.9, 0.01, 0),
        (0.9, 0.01, 1),
        (0.9, 0.02, 0),
        (0.9, 0.02, 1),
    ]
    values = sweep.trial_values(run_cfg)
    np.testing.assert_array_equal(
        np.asarray(values["tau"][:6]), np.float32([0.01, 0.01, 0.02, 0.02, 0.05, 0.05])
    )
    keys = np.asarray(sweep.trial_keys(run_cfg))
    np.testing.assert_array_equal(keys[0], keys[2])  # seed 0 of every value: one key
    assert not np.array_equal(keys[0], keys[1])


@pytest.mark.parametrize("name", ["ppo", "sac"])
def test_every_declared_sweepable_field_traces_as_a_value(name):
    """Each SWEEPABLE field, swept at once, traces through init and a chunk: no shape or
    Python branch depends on it (a field that did would raise a tracer error here)."""
    spec = algorithms()[name]
    fields = spec.config.SWEEPABLE
    base = (
        SAC_TINY[1:]
        if name == "sac"
        else [
            "env=pointmass",
            "total_steps=512",
            "algo.num_envs=4",
            "algo.rollout_steps=64",
            "algo.num_minibatches=4",
        ]
    )
    sweeps = [
        f"sweep.algo.{f}=[{0.5 if f in ('gamma', 'tau', 'gae_lambda', 'clip_eps') else -1.0 if f == 'target_entropy' else 0.1},0.6]"
        for f in fields
    ]
    run_cfg, algo_cfg, _ = cli.build([f"algo={name}", *base, *sweeps])
    algo, env = spec.load(), envs.from_config(run_cfg.env)
    keys, values = sweep.trial_keys(run_cfg), sweep.trial_values(run_cfg)
    assert set(values) == set(fields)
    state = jax.eval_shape(over_seeds(sweep.init_fn(algo, algo_cfg, env, True), 2), keys, values)
    chunk = over_seeds(sweep.chunk_fn(algo, algo_cfg, env, 1, True), 2)
    _, metrics = jax.eval_shape(chunk, state, values, 0, algo_cfg.num_iterations)
    assert metrics["eval_return"].shape == (run_cfg.trials, 1)


@pytest.mark.parametrize(
    "override, named",
    [
        ("sweep.algo.num_envs=[1,2]", "sweep.algo.num_envs: num_envs shapes the program"),
        ("sweep.algo.batch_size=[32,64]", "sweep.algo.batch_size: batch_size shapes"),
        ("sweep.algo.clip_eps=[0.1]", "sweep.algo.clip_eps is not an option of algo=sac"),
        ("sweep.algo.nonsense=[1]", "sweep.algo.nonsense is not an option"),
        ("sweep.algo.gamma=0.9", "sweep.algo.gamma must be a non-empty list of numbers"),
        ("sweep.algo.gamma=[]", "sweep.algo.gamma must be a non-empty list of numbers"),
        ("sweep.algo.gamma=[0.9,abc]", "sweep.algo.gamma must be a non-empty list of numbers"),
        ("sweep.algo.gamma=[0.9,0.9]", "sweep.algo.gamma must be a list of distinct values"),
        ("sweep.algo.gamma=[0.9,1.5]", "sweep.algo.gamma=1.5: algo.gamma must be in [0, 1]"),
        ("sweep.algo.learning_rate=[0,1e-3]", "sweep.algo.learning_rate=0: algo.learning_rate"),
        ("sweep.env.episode_length=[10]", "sweep.env"),
    ],
)
def test_what_cannot_be_swept_is_refused_in_one_line(override, named):
    with pytest.raises(cli.CommandLineError) as e:
        cli.build([*SAC_TINY, override])
    message = str(e.value)
    assert named in message and "\n" not in message
