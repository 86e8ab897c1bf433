"""Scoring saved policies: the policy file, MJX returns, and Gymnasium's own Hopper-v4."""

import os

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from rlbench import envs, evaluate
from rlbench.algos import ppo
from rlbench.algos.ppo import PPOConfig
from rlbench.config import EnvConfig, RunConfig, config_dict
from rlbench.core.parallel import over_seeds, seed_keys
from rlbench.evaluation import gymnasium
from rlbench.evaluation.loading import load_run
from rlbench.storage import results

# one worker builds the run and its Gymnasium comparison once for all tests (pytest -n 2 --dist loadgroup)
pytestmark = pytest.mark.xdist_group("evaluate")

pytest.importorskip("gymnasium")


@pytest.fixture(scope="module")
def hopper_run(tmp_path_factory):
    """A run directory holding only config.yaml and policy.msgpack (no checkpoint), with a
    non-trivial policy: random weights and observation statistics far from identity, so that a
    policy applied without its normalisation would act differently."""
    run_dir = str(tmp_path_factory.mktemp("hopper_run"))
    # a 300-step time limit: a third of the MJX scan; Gymnasium's episodes are capped alike
    run_cfg = RunConfig(algo="ppo", seeds=2, env=EnvConfig(name="hopper", episode_length=300))
    cfg = PPOConfig(
        total_steps=2048, num_envs=1, rollout_steps=2048, normalize_obs=True, actor_hidden=(8,)
    )
    results.write_config(run_dir, results.config_yaml(config_dict(run_cfg, cfg)))
    env = envs.TrainEnv(envs.make("hopper"), 300)
    state = jax.jit(over_seeds(lambda k: ppo.init(cfg, env, k)))(seed_keys(0, 2))
    policy = ppo.policy_of(state)
    # The init's own weights: small actions, so an episode lasts long enough for its return to
    # mean something, and float32-vs-float64 chaos (which large random torques amplify within a
    # few dozen steps) stays below the 10% criterion.
    stats = policy["obs_stats"].replace(
        mean=jnp.full_like(policy["obs_stats"].mean, 0.05),
        var=jnp.full_like(policy["obs_stats"].var, 4.0),
    )
    policy["obs_stats"] = stats
    results.write_policy(run_dir, policy)
    return run_dir, cfg, policy


def test_policy_file_round_trips(hopper_run):
    run_dir, _, policy = hopper_run
    loaded = load_run(run_dir).policy
    for a, b in zip(jax.tree.leaves(policy), jax.tree.leaves(loaded), strict=True):
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))


@pytest.fixture(scope="module")
def cli_report(hopper_run):
    """One run of ``python -m rlbench.evaluate RUN_DIR --gymnasium`` (the compile-heavy part, once)."""
    import contextlib
    import io

    run_dir = hopper_run[0]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        evaluate.main([run_dir, "--gymnasium", "--episodes", "10"])
    return out.getvalue(), results.read_json(os.path.join(run_dir, "gymnasium_eval.json"))


def test_cli_writes_the_comparison(cli_report):
    out, report = cli_report
    assert "| seed | MJX | Gymnasium |" in out
    assert np.asarray(report["gymnasium_returns"]).shape == (2, 10)
    assert np.asarray(report["mjx_returns"]).shape == (2, 10)


def test_gymnasium_scores_agree_with_mjx(cli_report):
    # the same deterministic policy in the same physics from nearby random starts
    _, report = cli_report
    mjx = np.asarray(report["mjx_returns"])
    assert mjx.mean() > 10, mjx  # episodes long enough for the comparison to mean something
    # Measured here: 171.9 vs 176.3 and 131.2 vs 121.3 (gaps 2.6% and 7.6%; all seeds 1.9%). An
    # untrained policy's episodes end by falling, and when they fall differs between float32 MJX
    # and float64 MuJoCo by chaos, so one seed's 10 episodes may drift past 10% on another CPU;
    # the mean over seeds is held to the 10% criterion, each seed to 20%. That the normalisation
    # is applied is checked directly below.
    assert abs(report["gymnasium_mean"] - report["mjx_mean"]) <= 0.1 * report["mjx_mean"], report
    assert max(report["relative_gap_per_seed"]) <= 0.2, report
    # and the two seeds' policies really differ (each seed's own parameters were used)
    assert not np.isclose(mjx[0].mean(), mjx[1].mean())


def test_normalisation_is_part_of_the_policy(hopper_run):
    run_dir, cfg, policy = hopper_run
    obs = jnp.linspace(-1, 1, 11)[None]
    one = jax.tree.map(lambda x: x[0], policy)
    with_stats = ppo.act_policy(cfg, 3, one, obs)
    plain = ppo.act_policy(cfg.__class__(**{**cfg.__dict__, "normalize_obs": False}), 3, one, obs)
    assert not np.allclose(with_stats, plain)


def test_no_gymnasium_counterpart_is_refused_before_work(tmp_path):
    run_cfg = RunConfig(algo="ppo", seeds=1, env=EnvConfig(name="pointmass"))
    results.write_config(
        str(tmp_path), results.config_yaml(config_dict(run_cfg, PPOConfig(total_steps=2048)))
    )
    with pytest.raises(SystemExit):
        evaluate.main([str(tmp_path), "--gymnasium"])


def test_seeds_played_in_worker_processes_score_the_same(hopper_run):
    """--workers: the seeds in spawned processes give exactly the one-process returns, and the
    check writes the episodes the videos and gait labels reuse."""
    run = load_run(hopper_run[0])
    one, lengths, first = gymnasium.gymnasium_returns(run, 2, 7, workers=1)
    two, lengths2, first2 = gymnasium.gymnasium_returns(run, 2, 7, workers=2)
    np.testing.assert_array_equal(one, two)
    np.testing.assert_array_equal(lengths, lengths2)
    np.testing.assert_array_equal(first["qpos"], first2["qpos"])


def test_ctrl_c_ends_an_evaluation_at_once(hopper_run, tmp_path):
    """rlbench.evaluate stops within seconds of Ctrl-C in the middle of its Gymnasium episodes,
    with status 130 and one line. (The MJX returns come from a summary, as in a study's check,
    so that the episodes start as soon as the policy is loaded.)"""
    import queue
    import shutil
    import signal
    import subprocess
    import sys
    import threading
    import time

    run_dir = str(tmp_path / "run")
    shutil.copytree(hopper_run[0], run_dir)
    summary = {"algo": "ppo", "env": "hopper", "seeds": 2, "final_return_per_seed": [1.0, 1.0]}
    results.write_json(os.path.join(run_dir, "summary.json"), {**summary, "final_return_mean": 1.0})
    env = {**os.environ, "JAX_PLATFORMS": "cpu", "PYTHONUNBUFFERED": "1"}
    cmd = [sys.executable, "-m", "rlbench.evaluate", run_dir, "--gymnasium", "--mjx-from-summary"]
    p = subprocess.Popen(
        cmd + ["--episodes", "500"],
        env=env,
        stdout=subprocess.DEVNULL,  # not the test worker's own stdout
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    lines: queue.Queue = queue.Queue()
    reader = threading.Thread(target=lambda: [lines.put(x) for x in p.stderr], daemon=True)
    reader.start()
    seen = []
    while not any("Gymnasium: 500 episodes per seed" in x for x in seen):
        seen.append(lines.get(timeout=120))
    time.sleep(1)  # into the first seed's episodes (500 of them take far longer)
    assert p.poll() is None
    t0 = time.time()
    p.send_signal(signal.SIGINT)
    code = p.wait(timeout=30)
    reader.join(timeout=10)  # the rest of its output
    while not lines.empty():
        seen.append(lines.get())
    err = "".join(seen)
    assert code == 130 and time.time() - t0 < 10 and "interrupted" in err, err[-2000:]
    assert "Traceback" not in err and "seed 1/2" not in err, err
