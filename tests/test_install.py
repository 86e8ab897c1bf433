"""A wheel of rlbench, installed into a fresh virtual environment, runs every command from
outside the repository: the configuration files travel inside the package."""

import os
import subprocess
import sys
import sysconfig

import pytest

from tests.conftest import in_venv, render_probe

# one worker builds the wheel, the venv and the quick study once (tests/conftest.py's fixtures)
pytestmark = pytest.mark.xdist_group("quick")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_the_wheel_carries_the_configs(installed):
    import zipfile

    _, wheel = installed
    names = zipfile.ZipFile(wheel).namelist()
    for needed in (
        "rlbench/configs/config.yaml",
        "rlbench/configs/algo/ppo_base.yaml",
        "rlbench/configs/experiment/quick.yaml",
        "rlbench/configs/study/paper.yaml",
        "rlbench/configs/solver/capped.yaml",
    ):
        assert needed in names, needed
    # every subpackage of rlbench/ (pyproject.toml lists them: a new one missing fails here)
    for d, _, files in os.walk(os.path.join(ROOT, "rlbench")):
        if "__init__.py" in files:
            rel = os.path.relpath(os.path.join(d, "__init__.py"), ROOT).replace(os.sep, "/")
            assert rel in names, rel


@pytest.mark.parametrize(
    "script", ["rlbench-run", "rlbench-study", "rlbench-report", "rlbench-video", "rlbench-eval"]
)
def test_every_console_script_answers_help(installed, script, tmp_path):
    env_dir, _ = installed
    out = in_venv(env_dir, script, "--help", cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "rlbench" in (out.stdout + out.stderr).lower()


def test_the_installed_package_runs_the_main_job_outside_the_repository(installed, quick_study):
    """README's main job, the quick study, from the wheel in a directory that is not the
    checkout; its report answers from its run files (tests/test_study.py checks how)."""
    from tests.test_study import check_quick_study

    env_dir, _ = installed
    root, out = quick_study
    where = in_venv(
        env_dir, "python", "-c", "import rlbench; print(rlbench.__file__)", cwd=root
    ).stdout
    assert str(env_dir) in where and ROOT not in where  # the wheel's copy, not the checkout
    assert out.returncode == 0, out.stderr[-3000:]
    films = bool(render_probe().get("backend"))
    assert films or out.stderr.count("videos skipped") == 1, out.stderr[-3000:]
    check_quick_study(os.path.join(root, "studies"), films)


def _clean_env():
    return {**{k: v for k, v in os.environ.items() if k != "PYTHONPATH"}, "JAX_PLATFORMS": "cpu"}


def test_a_source_checkout_on_pythonpath_runs_uninstalled(tmp_path):
    """As on a GPU host, where the checkout is on PYTHONPATH and nothing is installed: without
    site's .pth files (so no editable install's mapping), ``rlbench.configs`` is the top-level
    configs/ folder and a command composes its configuration."""
    deps = sysconfig.get_paths()["purelib"]
    env = {**_clean_env(), "PYTHONPATH": os.pathsep.join([ROOT, deps])}
    code = (
        "import rlbench.configs, importlib.resources as r; from rlbench import cli;"
        "print(rlbench.configs.__path__[0]);"
        "print((r.files('rlbench.configs') / 'study' / 'paper.yaml').is_file());"
        "print(cli.build(['experiment=tuned_ppo_halfcheetah'])[1].num_envs)"
    )
    out = subprocess.run(
        [sys.executable, "-S", "-c", code],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split() == [os.path.join(ROOT, "configs"), "True", "2048"]
    out = subprocess.run(
        [sys.executable, "-S", "-m", "rlbench.run", "experiment=quick", "seeds=0"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
        timeout=300,
    )
    assert out.returncode == 2 and "seeds" in out.stderr, out.stderr[-2000:]
