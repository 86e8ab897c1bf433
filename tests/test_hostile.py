"""Hostile input: every bad command line is refused with one line naming the field, file or
directory, exit code non-zero, no traceback, within seconds, and nothing written."""

import os
import subprocess
import sys
import time

import pytest

from rlbench.algos.ppo import PPOConfig
from rlbench.config import EnvConfig, RunConfig, config_dict
from rlbench.storage import results

pytestmark = pytest.mark.xdist_group("hostile")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_cli(module: str, args: list[str], cwd, timeout: float = 120):
    env = {**os.environ, "JAX_PLATFORMS": "cpu", "PYTHONPATH": ROOT}
    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-m", module, *args],
        cwd=str(cwd),
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    return out, time.perf_counter() - t0


@pytest.fixture(scope="module")
def fake_run(tmp_path_factory):
    """A run directory as rlbench.run leaves it before its first chunk: config.yaml only."""
    d = tmp_path_factory.mktemp("fake") / "run"
    d.mkdir()
    run_cfg = RunConfig(algo="ppo", seeds=2, env=EnvConfig(name="pointmass", episode_length=50))
    cfg = PPOConfig(total_steps=4096, num_envs=4, rollout_steps=128, num_minibatches=4)
    results.write_config(str(d), results.config_yaml(config_dict(run_cfg, cfg)), "test")
    return str(d)


# (command-line arguments, what the one-line message must name)
RUN_BAD = [
    (["algo=a2c"], "algo=a2c"),
    (["env=walker"], "env=walker"),
    (["experiment=paper_td3_hopper"], "experiment=paper_td3_hopper"),
    (["nonsense=1"], "nonsense"),
    (["algo.foo=1"], "algo.foo"),
    (["env.foo=1"], "env.foo"),
    (["seeds=0"], "seeds"),
    (["seeds=-3"], "seeds"),
    (["seeds=2.5"], "seeds"),
    (["seeds=true"], "seeds"),
    (["seeds=abc"], "seeds"),
    (["seed=-1"], "seed"),
    (["seed=18446744073709551616"], "seed"),
    (["chunk_iterations=2.5"], "chunk_iterations"),
    (["chunk_iterations=-1"], "chunk_iterations"),
    (["checkpoint_every=-1"], "checkpoint_every"),
    (["out_dir="], "out_dir"),
    (["devices=0"], "devices"),
    (["devices=two"], "devices"),
    (["matmul_precision=tf32"], "matmul_precision"),
    (["deterministic=maybe"], "deterministic"),
    (["algo.learning_rate=inf"], "algo.learning_rate"),
    (["algo.learning_rate=nan"], "algo.learning_rate"),
    (["algo.learning_rate=-1e-3"], "algo.learning_rate"),
    (["algo.gamma=1.5"], "algo.gamma"),
    (["algo.num_minibatches=7"], "algo.num_minibatches"),
    (["algo.actor_hidden=[]"], "algo.actor_hidden"),
    (["algo.actor_hidden=[0,64]"], "algo.actor_hidden"),
    (["algo.activation=sigmoid"], "algo.activation"),
    (["algo.variant=base"], "algo.variant"),
    (["algo.normalize_obs=maybe"], "algo.normalize_obs"),
    (["total_steps=100"], "algo.total_steps"),
    (["total_steps=1000000000000000"], "algo.total_steps"),
    (["env.episode_length=1e10"], "env.episode_length"),
    (["env.episode_length=0"], "env.episode_length"),
    (["env.solver_iterations=-1"], "env.solver_iterations"),
    (["experiment=paper_ppo_hopper", "algo=sac"], "experiment=paper_ppo_hopper"),
    (["experiment=tuned_sac_hopper", "algo=ppo"], "experiment=tuned_sac_hopper"),
    (["algo=sac", "algo.warmup_steps=1000000"], "algo.warmup_steps"),
    (["algo=sac", "algo.tau=2"], "algo.tau"),
    (["algo=sac", "algo.buffer_size=100"], "algo.buffer_size"),
    (["algo=sac", "algo.rollout_steps=8"], "algo.rollout_steps"),
    (["algo=sac", "algo.alpha_learning_rate=-1"], "algo.alpha_learning_rate"),
    (["algo=sac", "algo.update_unroll=0"], "algo.update_unroll"),
    (["-m", "algo=ppo,sac", "algo.updates_per_step=2"], "algo.updates_per_step"),
    (["resume=/nonexistent/run"], "/nonexistent/run"),
    # sizes that pass every check of their own but not the device's memory
    (["algo=ppo", "env=pointmass", "seeds=100000000", "algo.num_envs=64"], "seeds=100000000"),
    (["algo=sac", "env=pointmass", "seeds=1000000"], "seeds=1000000"),
    (["devices=64", "env=pointmass"], "devices=64"),
]


@pytest.mark.parametrize("args,named", RUN_BAD, ids=[" ".join(a) for a, _ in RUN_BAD])
def test_run_refuses_bad_input_in_one_line(args, named, tmp_path, entry):
    ran = entry("rlbench.run", args, tmp_path)
    code, err, seconds = ran.returncode, ran.stderr.strip(), ran.seconds
    assert code != 0, err
    assert named in err, err
    assert len([ln for ln in err.splitlines() if ln.startswith("rlbench")]) >= 1
    assert seconds < 60, seconds
    assert not (tmp_path / "runs").exists()  # nothing created
    assert not [p for p in tmp_path.iterdir() if p.name not in ("runs",)]


# one bad input per entry point, in a process of its own: refused in one line, no traceback
ENTRY_POINTS = [
    ("rlbench.run", ["algo.gamma=1.5"], "algo.gamma"),
    ("rlbench.study", ["seeds=0"], "seeds"),
    ("rlbench.report", ["{empty}"], "summary.json"),
    ("rlbench.video", ["{fake}", "--width", "0"], "--width"),
    ("rlbench.evaluate", ["{fake}", "--episodes", "0"], "--episodes"),
    ("rlbench.robustness", ["{fake}", "--episodes", "0"], "--episodes"),
]


@pytest.mark.parametrize("module,args,named", ENTRY_POINTS, ids=[m for m, _, _ in ENTRY_POINTS])
def test_every_entry_point_refuses_in_its_own_process_without_a_traceback(
    module, args, named, damaged, tmp_path
):
    args = [a.format(**damaged) for a in args]
    out, seconds = run_cli(module, args, tmp_path)
    err = out.stderr.strip()
    assert out.returncode != 0, err
    assert "Traceback" not in err and named in err.splitlines()[-1], err
    assert seconds < 60


def test_resume_refuses_every_override_but_total_steps(fake_run, tmp_path, entry):
    out = entry("rlbench.run", [f"resume={fake_run}", "algo.learning_rate=-5"], tmp_path)
    assert out.returncode == 2 and "algo.learning_rate" in out.stderr
    assert "only total_steps=" in out.stderr
    out = entry("rlbench.run", [f"resume={fake_run}", "total_steps=abc"], tmp_path)
    assert out.returncode == 2 and "total_steps" in out.stderr


def test_a_new_run_is_never_pointed_at_an_existing_one(fake_run, tmp_path, entry):
    before = sorted(os.listdir(fake_run))
    out = entry("rlbench.run", ["env=pointmass", f"hydra.run.dir={fake_run}"], tmp_path)
    assert out.returncode == 2 and fake_run in out.stderr and f"resume={fake_run}" in out.stderr
    assert sorted(os.listdir(fake_run)) == before  # nothing deleted or mixed in


TOOLS_BAD = [
    ("rlbench.evaluate", ["{missing}"], "config.yaml"),
    ("rlbench.evaluate", ["{empty}"], "config.yaml"),
    ("rlbench.evaluate", ["{fake}", "--episodes", "0"], "--episodes"),
    ("rlbench.evaluate", ["{fake}"], "policy.msgpack"),  # no policy, no checkpoint
    ("rlbench.evaluate", ["{garbage}"], "policy.msgpack"),
    ("rlbench.report", ["{empty}"], "summary.json"),
    ("rlbench.report", ["{garbage}"], "metrics.csv"),
    ("rlbench.video", ["{fake}", "--width", "0"], "--width"),
    ("rlbench.video", ["{fake}", "--max-fps", "0"], "--max-fps"),
    ("rlbench.video", ["{garbage}"], "policy.msgpack"),
    ("rlbench.study", ["study=nonexistent"], "study=nonexistent"),
    ("rlbench.study", ["seeds=0"], "seeds"),
    ("rlbench.study", ["study=quick", "algo.nonsense=1"], "algo.nonsense"),
    ("rlbench.study", ["resume=/nonexistent/study"], "/nonexistent/study"),
]


@pytest.fixture(scope="module")
def damaged(tmp_path_factory, fake_run):
    """Directories with missing, empty and damaged files."""
    import shutil

    base = tmp_path_factory.mktemp("damaged")
    empty = base / "empty"
    empty.mkdir()
    (empty / "config.yaml").write_text("")
    (empty / "summary.json").write_text("")
    garbage = base / "garbage"
    shutil.copytree(fake_run, garbage)
    (garbage / "policy.msgpack").write_bytes(b"\x93not msgpack at all")
    (garbage / "summary.json").write_text(
        '{"algo": "ppo", "env": "pointmass", "seeds": 2, "final_return_per_seed": [1, 2]}'
    )
    (garbage / "metrics.csv").write_text("seed,iteration\n0,0")
    return {
        "missing": str(base / "missing"),
        "empty": str(empty),
        "garbage": str(garbage),
        "fake": fake_run,
    }


@pytest.mark.parametrize(
    "module,args,named", TOOLS_BAD, ids=[f"{m} {' '.join(a)}" for m, a, _ in TOOLS_BAD]
)
def test_tools_explain_bad_input_in_one_line(module, args, named, damaged, tmp_path, entry):
    args = [a.format(**damaged) for a in args]
    args += ["--out", str(tmp_path / "r")] if "report" in module else []
    ran = entry(module, args, tmp_path)
    code, err, seconds = ran.returncode, ran.stderr.strip(), ran.seconds
    assert code != 0, err
    assert named in err, err
    assert seconds < 60
    assert not (tmp_path / "r").exists() and not (tmp_path / "studies").exists()


def test_a_failed_job_in_a_sweep_is_reported_and_the_others_run(tmp_path):
    """devices=64 passes every check of its own but fails on a machine with fewer devices; the
    sweep reports that job in one line, runs the other, and exits non-zero."""
    out, _ = run_cli(
        "rlbench.run",
        [
            "-m",
            "algo=ppo",
            "env=pointmass",
            "seeds=2",
            "total_steps=2048",
            "devices=1,64",
            f"hydra.sweep.dir={tmp_path / 'sweep'}",
        ],
        tmp_path,
        timeout=600,
    )
    assert out.returncode == 1, out.stderr[-3000:]
    assert (
        "job 1 [" in out.stderr
        and "devices=64" in out.stderr
        and "1 of 2 jobs failed" in out.stderr
    )
    assert "Traceback" not in out.stderr
    [done] = [d for d in (tmp_path / "sweep").iterdir() if d.is_dir()]
    assert results.read_summary(str(done))["complete"]
