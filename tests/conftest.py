import dataclasses
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import venv

import pytest

# Tests run on the CPU with small batches; keep XLA from grabbing every core's worth of threads.
# Rendering is rlbench's own choice, as for a user (rlbench.rendering): MUJOCO_GL is not set here.
os.environ.setdefault("JAX_PLATFORMS", "cpu")

# One persistent XLA compilation cache for the whole test session: the pytest-xdist workers and
# every subprocess a test starts (the CLI, the benchmark scripts, the resumed runs) inherit it, so
# a program that several tests compile with the same shapes (a grid run and its resume, the
# sharded runs) compiles once. The process that creates it removes it at the end; a directory
# given from outside is left alone. Results are the same with or without it: XLA keys an entry
# on the program, its compile options and flags, and the backend.
_OWNS_CACHE = "JAX_COMPILATION_CACHE_DIR" not in os.environ
if _OWNS_CACHE:
    os.environ["JAX_COMPILATION_CACHE_DIR"] = tempfile.mkdtemp(prefix="rlbench-test-xla-cache-")
    os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "0.5")


# the studies' cost table (rlbench.studies.costs) in the session's own folder, not the user's
os.environ.setdefault(
    "RLBENCH_COST_TABLE", os.path.join(os.environ["JAX_COMPILATION_CACHE_DIR"], "costs.json")
)


def pytest_unconfigure(config):
    if _OWNS_CACHE:
        shutil.rmtree(os.environ["JAX_COMPILATION_CACHE_DIR"], ignore_errors=True)


_RENDERS: dict = {}


def render_probe() -> dict:
    """What ``rlbench.rendering.probe`` finds on this machine, asked once per test process."""
    if not _RENDERS:
        from rlbench.runtime import rendering

        _RENDERS.update(rendering.probe())
    return _RENDERS


@pytest.fixture
def renders():
    """Skips a test that needs pixels where nothing renders here, with the probe's one line."""
    found = render_probe()
    if not found.get("backend"):
        pytest.skip(f"needs pixels: {found['reason']}")
    return found


ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@dataclasses.dataclass
class Ran:
    """What an entry point's ``main(args)`` left when called in this process: its exit code,
    what it printed, and its seconds (the fields of a completed process that tests read)."""

    returncode: int
    stdout: str
    stderr: str
    seconds: float


@pytest.fixture
def entry(capfd, monkeypatch):
    """Calls ``module.main(args)`` in this process, in ``cwd`` -> ``Ran``: an exit by SystemExit
    gives its code, a return 0; any other exception fails the test, as a traceback would on the
    command line. For the error paths and quick commands, which need no process of their own:
    each entry point's own process is checked once, without a traceback, by test_hostile.py."""
    import importlib
    import time

    def call(module: str, args, cwd=None) -> Ran:
        main = importlib.import_module(module).main
        if cwd is not None:
            monkeypatch.chdir(cwd)
        monkeypatch.setattr(sys, "argv", [module, *args])
        capfd.readouterr()
        t0 = time.perf_counter()
        code = 0
        try:
            main(list(args))
        except SystemExit as stop:
            code = stop.code if isinstance(stop.code, int) else (0 if stop.code is None else 1)
        seconds = time.perf_counter() - t0
        out = capfd.readouterr()
        return Ran(code, out.out, out.err, seconds)

    return call


def in_venv(env_dir, command, *args, cwd, timeout=300):
    """A command of a venv (``bin/<command>``) run in ``cwd`` on the CPU, its output captured;
    the checkout is not on its path."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    return subprocess.run(
        [str(env_dir / "bin" / command), *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env={**env, "JAX_PLATFORMS": "cpu"},
        timeout=timeout,
    )


@pytest.fixture(scope="session")
def installed(tmp_path_factory):
    """A venv holding only the rlbench wheel; its dependencies are this environment's, seen
    through a .pth path entry (so nothing is downloaded), never the repository's sources. For
    tests in xdist_group("quick"), so that one worker builds it once."""
    base = tmp_path_factory.mktemp("install")
    wheels = base / "wheels"
    clean = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # only the wheel's rlbench
    out = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), ROOT],
        capture_output=True,
        text=True,
        timeout=600,
        env=clean,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    [wheel] = list(wheels.glob("rlbench-*.whl"))
    env_dir = base / "venv"
    venv.create(env_dir, with_pip=True)
    site = subprocess.run(
        [
            str(env_dir / "bin" / "python"),
            "-c",
            "import sysconfig; print(sysconfig.get_paths()['purelib'])",
        ],
        capture_output=True,
        text=True,
    ).stdout.strip()
    with open(os.path.join(site, "dependencies.pth"), "w") as f:
        f.write(sysconfig.get_paths()["purelib"] + "\n")
    out = subprocess.run(
        [str(env_dir / "bin" / "python"), "-m", "pip", "install", "-q", "--no-deps", str(wheel)],
        capture_output=True,
        text=True,
        timeout=600,
        env=clean,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    return env_dir, wheel


def pytest_addoption(parser):
    parser.addoption(
        "--reuse-quick-study",
        action="store_true",
        help="read the quick study the last full test run made (pytest's cache) instead of "
        "running it again: for a second pass over tests that only read it (.ci/run's browser test)",
    )
    parser.addoption(
        "--compile-census",
        metavar="FILE",
        default=None,
        help="write to FILE, per test, the XLA programs it added to the session's compilation "
        "cache (what the suite compiles, and where; exact without xdist: -p no:xdist)",
    )


_CENSUS: dict = {}


def _cache_entries() -> set:
    d = os.environ["JAX_COMPILATION_CACHE_DIR"]
    return {n for n in os.listdir(d) if n.endswith("-cache")} if os.path.isdir(d) else set()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    if not item.config.getoption("--compile-census"):
        yield
        return
    before = _cache_entries()
    yield
    added = sorted(_cache_entries() - before)
    if added:  # a program's name: its function's, less the cache key's hash
        _CENSUS[item.nodeid] = [n.rsplit("-", 2)[0] for n in added]


def pytest_sessionfinish(session):
    path = session.config.getoption("--compile-census")
    if path and _CENSUS:
        worker = os.environ.get("PYTEST_XDIST_WORKER")
        path = f"{path}.{worker}" if worker else path
        ranked = sorted(_CENSUS.items(), key=lambda kv: -len(kv[1]))
        with open(path, "w") as f:
            json.dump({test: {"programs": len(p), "names": p} for test, p in ranked}, f, indent=1)


@pytest.fixture(scope="session")
def quick_study(request, tmp_path_factory):
    """README's main job run once per test run, from the installed wheel in a directory that is
    not the checkout: (that directory, the completed process). The tests that read a quick study
    share it (tests in xdist_group("quick")); a copy is kept in pytest's cache for
    ``--reuse-quick-study``."""
    cache = getattr(request.config, "cache", None)
    kept = cache.mkdir("quick_study") if cache is not None else None
    if request.config.getoption("--reuse-quick-study"):
        if kept is None or not (kept / "process.json").exists():
            pytest.fail("--reuse-quick-study: no quick study kept by an earlier full run")
        done = json.loads((kept / "process.json").read_text())
        return str(kept), subprocess.CompletedProcess(**done)
    env_dir, _ = request.getfixturevalue("installed")
    root = tmp_path_factory.mktemp("main_job")
    out = in_venv(
        env_dir, "rlbench-study", "study=quick", "out_dir=studies", cwd=root, timeout=1500
    )
    if kept is not None:
        shutil.rmtree(kept, ignore_errors=True)
        shutil.copytree(root, kept)
        done = {"args": out.args, "returncode": out.returncode}
        done.update(stdout=out.stdout, stderr=out.stderr)
        (kept / "process.json").write_text(json.dumps(done))
    return str(root), out


# The development lane, ``pytest -m "not slow"`` (README): what trains, compiles a MuJoCo body,
# runs a benchmark script, a study or a subprocess run is marked slow here, by module or name.
SLOW_MODULES = {
    "test_algos",
    "test_envs",
    "test_evaluate",
    "test_extending",
    "test_faults",
    "test_install",
    "test_report_page",
    "test_robustness",
    "test_run",
    "test_sharding",
    "test_study",
    "test_sweep",
}
SLOW_NAMES = ("_small", "driver_runs_a_plan", "failed_job_in_a_sweep", "video_of_a_few_frames")


def pytest_collection_modifyitems(config, items):
    for item in items:
        module = item.module.__name__.rsplit(".", 1)[-1]
        if module in SLOW_MODULES or any(n in item.name for n in SLOW_NAMES):
            item.add_marker(pytest.mark.slow)
