"""Robustness to perturbed physics (rlbench.robustness): the nominal setting is the plain
evaluation, each perturbation changes only its own model field, bad input is refused."""

import json
import os

import jax
import numpy as np
import pytest

from rlbench import envs
from rlbench import robustness as robustness_cli
from rlbench.config import algorithms, config_dict
from rlbench.config import hydra as cli
from rlbench.core.parallel import over_seeds, seed_keys
from rlbench.evaluation import robustness
from rlbench.evaluation.loading import load_run
from rlbench.evaluation.rollouts import mjx_returns
from rlbench.reporting import robustness as robustness_pages
from rlbench.storage import results

pytestmark = pytest.mark.xdist_group("robustness")


def policy_run(root, env_name: str = "halfcheetah", seeds: int = 2) -> str:
    """A PPO run directory holding its initial policies (a policy need not have learned for its
    episodes to be compared across settings). HalfCheetah by default: nothing compared here
    depends on the body, and its programs compile in about half of Hopper's time."""
    d = os.path.join(str(root), f"ppo_{env_name}")
    os.makedirs(d)
    run_cfg, algo_cfg, _ = cli.build(
        ["algo=ppo", f"env={env_name}", "env.episode_length=25", f"seeds={seeds}"]
        + ["total_steps=512", "algo.num_envs=4", "algo.rollout_steps=64", "algo.num_minibatches=4"]
    )
    results.write_config(d, results.config_yaml(config_dict(run_cfg, algo_cfg)), "test")
    algo, env = algorithms()["ppo"].load(), envs.from_config(run_cfg.env)
    state = jax.jit(over_seeds(lambda k: algo.init(algo_cfg, env, k)))(seed_keys(0, seeds))
    results.write_policy(d, jax.tree.map(np.asarray, algo.policy_of(state)))
    return d


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory):
    root = tmp_path_factory.mktemp("robust")
    d = policy_run(root)
    out = str(root / "out")
    quiet = lambda _: None
    records = robustness.evaluate_runs([d], 2, scales=(0.5, 1.0), noise=(0.0, 0.1), say=quiet)
    robustness_pages.write(out, records, quiet)
    return d, out, records[0]


def test_the_nominal_setting_is_the_plain_evaluation(evaluated):
    d, _, rec = evaluated
    nominal = np.asarray(rec["returns"][0])
    plain = mjx_returns(load_run(d), episodes=2)
    # the same episodes from the same keys; the model's fields are a batched input here and
    # constants folded into the plain program there: float32 rounding apart
    np.testing.assert_allclose(nominal, plain, rtol=1e-5)


def test_each_perturbation_changes_its_own_field_only():
    env = envs.make("hopper")
    base = {**robustness.NOMINAL}
    for kind, field in (
        ("mass", "body_mass"),
        ("friction", "geom_friction"),
        ("actuator_gain", "actuator_gainprm"),
    ):
        sys_ = robustness.perturb(env.sys, {**base, kind: 1.5})
        for name in ("body_mass", "body_inertia", "geom_friction", "actuator_gainprm"):
            a, b = np.asarray(getattr(sys_, name)), np.asarray(getattr(env.sys, name))
            if name == field or (kind == "mass" and name == "body_inertia"):
                if name in ("geom_friction", "actuator_gainprm"):
                    np.testing.assert_allclose(a[:, 0], 1.5 * b[:, 0])
                    np.testing.assert_array_equal(a[:, 1:], b[:, 1:])
                else:
                    np.testing.assert_allclose(a, 1.5 * b)
            else:
                np.testing.assert_array_equal(a, b)
    g = robustness.perturb(env.sys, {**base, "gravity": 0.5}).opt.gravity
    np.testing.assert_allclose(np.asarray(g), 0.5 * np.asarray(env.sys.opt.gravity))


def test_the_record_table_and_figure_hold_every_setting(evaluated):
    d, out, rec = evaluated
    kinds = {s["kind"] for s in rec["settings"]}
    assert kinds == {"nominal", *robustness.KINDS}
    assert np.asarray(rec["returns"]).shape == (len(rec["settings"]), 2, 2)
    for kind, rows in rec["curves"].items():
        assert [r["value"] for r in rows] == ([0.0, 0.1] if kind == "obs_noise" else [0.5, 1.0])
    # a lighter body with the same policy is a different episode
    mass = {r["value"]: r["mean"] for r in rec["curves"]["mass"]}
    assert mass[0.5] != mass[1.0]
    assert json.load(open(os.path.join(d, "robustness.json")))["curves"] == rec["curves"]
    text = open(os.path.join(out, "robustness.md")).read()
    assert "## actuator_gain" in text and "ppo_halfcheetah" in text
    assert os.path.getsize(os.path.join(out, "robustness_halfcheetah.png")) > 1000


def test_bad_input_is_refused_in_one_line(tmp_path, capsys):
    probe = policy_run(tmp_path, "pointmass")
    for argv, named in (
        ([str(tmp_path / "missing")], "config.yaml"),
        ([probe], "env.name=pointmass env.model=gymnasium cannot be perturbed"),
        (["--scales", "0.5,abc", probe], "--scales"),
        (["--scales", "0,1", probe], "--scales"),
        (["--noise", "-1", probe], "--noise"),
        (["--episodes", "0", probe], "--episodes"),
    ):
        capsys.readouterr()
        with pytest.raises(SystemExit) as e:
            robustness_cli.main(argv)
        # an argument's refusal is the exit's message; a run's, the entry point's one line
        said = e.value.code if isinstance(e.value.code, str) else capsys.readouterr().err.strip()
        assert e.value.code != 0 and named in said and "\n" not in said, (argv, said)
