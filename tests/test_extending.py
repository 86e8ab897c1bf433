"""An algorithm from outside rlbench: examples/rlbench_td3 registers TD3 with rlbench.register,
and rlbench's own commands train, evaluate, report and describe it with no change to rlbench."""

import json
import os
import subprocess
import sys

import pytest

from rlbench.config import ALGORITHMS, ConfigError, register
from rlbench.config import help as config_help

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [os.path.join(ROOT, "examples"), ROOT, env.get("PYTHONPATH", "")]
    )
    env["RLBENCH_ALGORITHMS"] = "rlbench_td3"
    env["JAX_PLATFORMS"] = "cpu"
    return env


def _run(args, cwd):
    return subprocess.run(
        [sys.executable, "-m", *args], cwd=cwd, env=_env(), capture_output=True, text=True
    )


def test_td3_registered_from_outside_trains_evaluates_and_reports(tmp_path):
    """algo=td3 composes from its own record, trains the probe task to a learned policy through
    rlbench.run (which evaluates it, as rlbench.evaluate does), rlbench.report reads its run,
    and its options are refused by their own checks."""
    run_dir = tmp_path / "td3"
    out = _run(
        [
            "rlbench.run",
            "algo=td3",
            "env=pointmass",
            "seeds=2",
            "total_steps=6000",
            "algo.warmup_steps=1000",
            "algo.num_envs=2",
            "algo.batch_size=64",
            "algo.actor_hidden=[32,32]",
            "algo.critic_hidden=[32,32]",
            "algo.learning_rate=1e-3",
            "algo.eval_every=2",
            f"hydra.run.dir={run_dir}",
        ],
        tmp_path,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["algo"] == "td3" and min(summary["final_return_per_seed"]) > 40  # of 50
    report = _run(["rlbench.report", str(run_dir), "--out", str(tmp_path / "r")], tmp_path)
    assert report.returncode == 0, report.stderr[-2000:]
    assert "| td3 | pointmass |" in (tmp_path / "r" / "report.md").read_text()
    bad = _run(["rlbench.run", "algo=td3", "algo.policy_delay=0"], tmp_path)
    assert bad.returncode != 0 and "algo.policy_delay" in bad.stderr.strip().splitlines()[-1]


def test_a_registered_algorithm_has_its_help_section_and_schema():
    """Registering (what importing the example does) adds algo=td3 to --help, with a section of
    its options titled from its record's docstring, and to the command-line schemas."""
    import importlib

    from rlbench.config import hydra as cli

    sys.path.insert(0, os.path.join(ROOT, "examples"))
    try:
        importlib.import_module("rlbench_td3")
        text = config_help.help_text()
        assert "ppo | ppo_base | sac | td3" in text
        assert "TD3 with target policy smoothing and delayed actor updates (algo=td3):" in text
        assert "algo.policy_delay=2" in text
        assert "of algo=td3; allowed: [" in cli._allowed("td3")
    finally:
        ALGORITHMS.pop("td3", None)
        sys.path.remove(os.path.join(ROOT, "examples"))
        sys.modules.pop("rlbench_td3", None)
        sys.modules.pop("rlbench_td3.td3", None)


def test_register_refuses_a_taken_name_a_bad_name_and_a_config_without_total_steps():
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class NoSteps:
        lr: float = 1.0

    @dataclass(frozen=True)
    class Mine:
        total_steps: int = 1000

    with pytest.raises(ConfigError, match="already registered"):
        register("sac", Mine, "somewhere")
    with pytest.raises(ConfigError, match="identifier"):
        register("my-algo", NoSteps, "somewhere")
    with pytest.raises(ConfigError, match="total_steps"):
        register("mine", NoSteps, "somewhere")
    assert "mine" not in ALGORITHMS
    same = ALGORITHMS["sac"]
    assert register("sac", same.config, same.module, label=same.label, sizes=same.sizes) == same


def test_a_plugin_that_does_not_import_is_refused_in_one_line(tmp_path):
    env = _env()
    env["RLBENCH_ALGORITHMS"] = "no_such_package_anywhere"
    out = subprocess.run(
        [sys.executable, "-m", "rlbench.run", "algo=sac"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
    )
    last = out.stderr.strip().splitlines()[-1]
    assert out.returncode != 0 and "RLBENCH_ALGORITHMS" in last and "no_such_package" in last


def _printed(code: str, cwd) -> list[str]:
    """The lines ``code`` prints in a process that has TD3 registered (MJX's notice left out)."""
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=cwd, env=_env(), capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr[-2000:]
    return [ln for ln in out.stdout.strip().splitlines() if "warp" not in ln]


def test_a_registered_algorithm_sweeps_the_fields_it_declares(tmp_path):
    """TD3's record declares SWEEPABLE: its fields sweep beside the seeds, others are refused."""
    code = (
        "from rlbench.config import hydra as cli\n"
        "r = cli.build(['algo=td3', 'env=pointmass', 'seeds=3', 'sweep.algo.tau=[0.01,0.02]'])[0]\n"
        "print(r.trials)\n"
        "try:\n"
        "    cli.build(['algo=td3', 'env=pointmass', 'sweep.algo.policy_delay=[1,2]'])\n"
        "except cli.CommandLineError as e:\n"
        "    print(e)\n"
    )
    lines = _printed(code, tmp_path)
    assert lines[0] == "6"
    assert lines[1].startswith("sweep.algo.policy_delay: policy_delay shapes the program")
    assert "sweepable for algo=td3: ['learning_rate', 'gamma', 'tau'" in lines[1]


def test_the_quick_preset_gives_an_outside_algorithm_the_sizes_it_registered(tmp_path):
    """experiment=quick has per-algorithm sizes in configs/experiment_algo/ for the built-in
    algorithms; TD3 brings its own (rlbench.register(..., quick=...)), which the command line
    still overrides, and an algorithm registered without them is refused in one line instead of
    training a full-size run."""
    code = (
        "from rlbench import config\nfrom rlbench.config import hydra as cli\n"
        "r, a, _ = cli.build(['algo=td3', 'env=hopper', 'experiment=quick'])\n"
        "print(a.total_steps, a.num_envs, list(a.actor_hidden), r.seeds)\n"
        "a = cli.build(['algo=td3', 'experiment=quick', 'total_steps=8000'])[1]\n"
        "print(a.total_steps)\n"
        "from rlbench_td3.td3 import TD3Config\n"
        "config.register('td3_plain', TD3Config, 'rlbench_td3.td3', schema=None)\n"
        "try:\n"
        "    cli.build(['algo=td3_plain', 'experiment=quick'])\n"
        "except cli.CommandLineError as e:\n"
        "    print(e)\n"
    )
    lines = _printed(code, tmp_path)
    assert lines[0] == "4000 4 [64, 64] 2" and lines[1] == "8000"
    assert lines[2].startswith("experiment=quick has no sizes for algo=td3_plain")


def test_the_names_of_earlier_releases_import_the_modules_that_moved():
    """A plugin written against rlbench's earlier top-level modules (``rlbench.buffer``,
    ``rlbench.checks``, ...) imports the same module objects from their new folders."""
    import importlib

    import rlbench

    for old, new in rlbench.MOVED.items():
        assert importlib.import_module(old) is importlib.import_module(new), old
    from rlbench.config import require

    assert importlib.import_module("rlbench.checks").require is require
