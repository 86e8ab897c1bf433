"""The benchmark scripts' logic at --small size (their real sizes run on the GPU)."""

import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _run(args, tmp_path, check=True, timeout=900):
    """A script's completed process, run on the CPU in tmp_path; ``check``: assert it succeeded."""
    env = {**os.environ, "JAX_PLATFORMS": "cpu"}
    out = subprocess.run(
        [sys.executable, *args],
        cwd=str(tmp_path),
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    if check:
        assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    return out


def test_physics_small(tmp_path):
    path = tmp_path / "physics.json"
    out = _run(
        [os.path.join(ROOT, "benchmarks", "physics.py"), "--small", "--out", str(path)], tmp_path
    )
    record = json.loads(path.read_text())
    assert record["device"] and record["jax_version"] and record["command"].startswith("python")
    rows = record["results"]
    assert [r["batch"] for r in rows] == [1, 2]
    assert all(r["env_steps_per_s"] > 0 and r["compile_s"] > 0 for r in rows)
    assert "| env | model | solver | batch |" in out.stdout


def test_physics_solver_spec():
    sys.path.insert(0, ROOT)
    from benchmarks.physics import parse_solver

    assert parse_solver("default") == (None, None)
    assert parse_solver("4x8") == (4, 8)
    with pytest.raises(SystemExit, match="--solvers"):
        parse_solver("four")


def _check_grid_record(record, concurrent):
    """Both probe runs ran to completion, one after the other or at once, with their budgets."""
    assert record["concurrent"] is concurrent
    assert [r["label"] for r in record["runs"]] == ["probe_ppo", "probe_sac"]
    for r in record["runs"]:
        assert r["returncode"] == 0 and r["summary"]["complete"], r
        assert r.get("concurrent_runs") == (2 if concurrent else None)
        assert r["budget_seconds"] == (290 if concurrent else 300)


@pytest.mark.xdist_group("grid")  # one worker: the second compiles from the cache
def test_grid_small_concurrent(tmp_path):
    path = tmp_path / "grid.json"
    grid = os.path.join(ROOT, "benchmarks", "grid.py")
    _run(
        [grid, "--small", "--concurrent", "--max-budget", "290"]
        + ["--work", str(tmp_path / "w"), "--out", str(path)],
        tmp_path,
    )
    _check_grid_record(json.loads(path.read_text()), concurrent=True)


@pytest.mark.xdist_group("grid")  # one worker: the second compiles from the cache
def test_grid_small_then_a_second_call_keeps_and_resumes(tmp_path):
    """A sequential grid completes both runs; a second grid call on the same work directory keeps
    a complete run and resumes one that an earlier call's budget stopped (its summary says
    incomplete and its checkpoint is there)."""
    work, grid = tmp_path / "w", os.path.join(ROOT, "benchmarks", "grid.py")
    _run([grid, "--small", "--work", str(work), "--out", str(tmp_path / "a.json")], tmp_path)
    first = json.loads((tmp_path / "a.json").read_text())
    _check_grid_record(first, concurrent=False)
    # make probe_sac look like a run its budget cut off: incomplete summary, checkpoint kept
    summary_path = work / "probe_sac" / "summary.json"
    summary = json.loads(summary_path.read_text())
    summary["complete"] = False
    summary_path.write_text(json.dumps(summary))
    assert (work / "probe_sac" / "checkpoint").is_dir()
    _run([grid, "--small", "--work", str(work), "--out", str(tmp_path / "b.json")], tmp_path)
    second = json.loads((tmp_path / "b.json").read_text())
    ppo, sac = second["runs"]
    assert ppo["earlier_call"] and ppo["summary"]["complete"] and "proc" not in ppo
    assert sac["resumed"] and sac["returncode"] == 0 and sac["summary"]["complete"]
    log = (work / "probe_sac.log").read_text()
    assert "resumed at iteration" in log and log.count("final return") == 2  # appended
    # the grid's wall-clock over both calls: the first ran both runs, the second only probe_sac
    assert [c["ran"] for c in second["calls"]] == [["probe_ppo", "probe_sac"], ["probe_sac"]]
    assert second["wall_seconds"] > 0 and first["wall_seconds"] > 0
    assert second["wall_seconds_all_calls"] == first["wall_seconds"] + second["wall_seconds"]
    assert second["calls_without_wall_clock"] == 0


def test_grid_call_killed_from_outside_stays_on_record(tmp_path):
    """A call is on record from its start: killed before it ends, it leaves a call without a
    wall-clock, which the next call counts apart (its total is then a lower bound)."""
    from benchmarks.grid import end_call, start_call, totals

    start_call(str(tmp_path), ["a", "b"])  # killed here
    start_call(str(tmp_path), ["b"])
    calls = end_call(str(tmp_path), 12.5)
    assert [(c["ran"], c["wall_seconds"]) for c in calls] == [(["a", "b"], None), (["b"], 12.5)]
    assert totals(calls) == {"wall_seconds_all_calls": 12.5, "calls_without_wall_clock": 1}


def _grid_error(args, tmp_path):
    """grid.py's exit status and stderr for arguments it must refuse before starting a run."""
    grid = os.path.join(ROOT, "benchmarks", "grid.py")
    out = _run([grid, *args], tmp_path, check=False, timeout=120)
    return out.returncode, out.stderr


def test_grid_refuses_bad_budgets_before_starting_anything(tmp_path):
    """A non-positive --max-budget (a GPU call's deadline already spent) or a runs-file line
    without a whole number of seconds is an argument error naming the field, file and line, and
    no work directory is made."""
    work = tmp_path / "w"
    rc, err = _grid_error(["--small", "--max-budget", "0", "--work", str(work)], tmp_path)
    assert rc == 2 and "--max-budget: 0 is not a positive number of seconds" in err
    runs = tmp_path / "runs.txt"
    runs.write_text("# label budget overrides\nok 60 algo=ppo\nbad ten algo=sac\n")
    rc, err = _grid_error(["--runs", str(runs), "--work", str(work)], tmp_path)
    assert rc == 2 and f"{runs}:3: run 'bad': budget 'ten'" in err
    runs.write_text("lonely\n")
    rc, err = _grid_error(["--runs", str(runs), "--work", str(work)], tmp_path)
    assert rc == 2 and f"{runs}:1: run 'lonely': budget ''" in err
    rc, err = _grid_error(["--work", str(work)], tmp_path)
    assert rc == 2 and "--runs: a runs file is needed" in err
    assert not work.exists()


def test_grid_resumes_a_run_killed_before_its_summary(tmp_path):
    """A run whose process was killed (its call ran past the device's limit) has checkpoints and
    no summary: the next call resumes it rather than starting it again. A complete summary keeps
    it; no checkpoint, or only orbax's unfinished save, starts it afresh."""
    from benchmarks.grid import resumable

    run_dir = tmp_path / "run"
    (run_dir / "checkpoint" / "step_8.orbax-checkpoint-tmp-17").mkdir(parents=True)
    assert not resumable(str(run_dir))  # an unfinished save only
    (run_dir / "checkpoint" / "step_8").mkdir()
    assert resumable(str(run_dir))  # killed before any summary
    (run_dir / "summary.json").write_text(json.dumps({"complete": False}))
    assert resumable(str(run_dir))  # stopped at its budget
    (run_dir / "summary.json").write_text(json.dumps({"complete": True}))
    assert not resumable(str(run_dir))
    assert not resumable(str(tmp_path / "never_started"))


def test_seeds_small(tmp_path):
    path = tmp_path / "seeds.json"
    script = os.path.join(ROOT, "benchmarks", "seeds.py")
    out = _run([script, "--small", "--overrides", "algo.num_envs=2", "--out", str(path)], tmp_path)
    record = json.loads(path.read_text())
    assert record["overrides"] == ["algo.num_envs=2"]
    # each preset's resolved environment is on record, solver limits included
    assert record["envs"]["ppo_small"]["name"] == "pointmass"
    assert set(record["envs"]["sac_small"]) >= {"solver_iterations", "ls_iterations"}
    rows = record["results"]
    assert [(r["preset"], r["seeds"]) for r in rows] == [
        ("ppo_small", 1),
        ("ppo_small", 2),
        ("sac_small", 1),
        ("sac_small", 2),
    ]
    for r in rows:
        assert r["run_s"] > 0 and r["compile_s"] > 0 and r["program_bytes"] > 0
        assert abs(r["speedup_vs_sequential"] - r["seeds"] / r["cost_vs_1_seed"]) < 1e-9
        if r["preset"] == "ppo_small":  # the override reached the program: 2 envs x 32 steps
            steps_per_seed = r["env_steps_per_s"] * r["run_s"] / r["seeds"]
            assert abs(steps_per_seed - 2 * 32) < 1e-6
    # two seeds' program holds about twice one seed's state
    by = {(r["preset"], r["seeds"]): r["program_bytes"] for r in rows}
    assert 1.5 < by[("ppo_small", 2)] / by[("ppo_small", 1)] < 2.5
    assert "| preset | seeds |" in out.stdout


def test_profile_small(tmp_path):
    path = tmp_path / "profile.json"
    _run([os.path.join(ROOT, "benchmarks", "profile.py"), "--small", "--out", str(path)], tmp_path)
    rows = json.loads(path.read_text())["results"]
    phases = {(r["preset"], r["phase"]) for r in rows}
    for phase in (
        "env step",
        "buffer insert",
        "buffer sample",
        "critic update (twin Q)",
        "actor update",
        "temperature update",
        "target update",
        "ablation: critic update, one Q",
        "ablation: actor update, no entropy",
        "WHOLE STEP",
    ):
        assert ("sac_small", phase) in phases, phase
    for phase in ("rollout", "advantages", "update epochs", "WHOLE STEP"):
        assert ("ppo_small", phase) in phases, phase
    reasons = [r for r in rows if r["phase"].startswith("study's reason")]
    assert len(reasons) == 4
    timed = [r for r in rows if "ms_per_call" in r]
    assert all(r["ms_per_call"] > 0 for r in timed)
    ceiling = {r["preset"]: r for r in rows if r["phase"].startswith("training / physics")}
    assert set(ceiling) == {"sac_small", "ppo_small"}
    for label, r in ceiling.items():  # the env steps are part of the whole step, so 0 < ratio
        whole = next(x for x in rows if x["preset"] == label and x["phase"] == "WHOLE STEP")
        assert 0 < r["share_of_step"] and whole["ms_per_step"] > 0


def test_scaling_small(tmp_path):
    path = tmp_path / "scaling.json"
    env_flags = {k: v for k, v in os.environ.items() if k != "XLA_FLAGS"}
    out = subprocess.run(
        [
            sys.executable,
            os.path.join(ROOT, "benchmarks", "scaling.py"),
            "--small",
            "--out",
            str(path),
        ],
        cwd=str(tmp_path),
        env={**env_flags, "JAX_PLATFORMS": "cpu"},
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    record = json.loads(path.read_text())
    assert record["visible"] == 4
    rows = record["results"]
    assert [(r["mode"], r["devices"], r["seeds"]) for r in rows] == [
        ("weak", 1, 1),
        ("weak", 2, 2),
        ("weak", 4, 4),
        ("strong", 1, 4),
        ("strong", 2, 4),
        ("strong", 4, 4),
    ]
    assert all(r["run_s"] > 0 and r["efficiency"] > 0 for r in rows)


def test_benchmark_presets_compose():
    """Every preset seeds.py and profile.py can time composes into valid configs here, before a
    GPU call spends time on it."""
    from benchmarks.common import compose
    from benchmarks.seeds import NO_EVAL, PRESETS

    for label, overrides in PRESETS.items():
        _, algo_cfg = compose([*overrides, "seeds=2", NO_EVAL])  # as seeds.build composes it
        assert algo_cfg.num_iterations >= 1, label


@pytest.mark.parametrize(
    "runs_file",
    sorted(f for f in os.listdir(os.path.join(ROOT, "benchmarks")) if f.startswith("runs_")),
)
def test_runs_files_compose(runs_file):
    """Every run a GPU call would start composes into valid configs here, before device time is
    spent on it: labels unique, budgets positive, overrides known, values allowed."""
    from benchmarks.common import compose
    from benchmarks.grid import read_runs

    runs = read_runs(os.path.join(ROOT, "benchmarks", runs_file))  # as grid.py reads it
    for label, budget, overrides in runs:
        assert budget > 0, (runs_file, label)
        run_cfg, algo_cfg = compose(overrides)
        assert algo_cfg.num_iterations >= 1, (runs_file, label)
    labels = [label for label, _, _ in runs]
    assert labels and len(labels) == len(set(labels)), runs_file


@pytest.mark.parametrize(
    "iterations, chunks, expected",
    [(15, 2, 5), (30, 4, 6), (7, 3, 1), (1, 4, 1), (12, 1, 6), (16, 4, 4)],
)
def test_brax_compare_chunks_cover_every_iteration(iterations, chunks, expected):
    """rlbench's side of brax_compare runs every iteration (its steps then set Brax's), in chunks
    of equal length, at least two where there are two iterations."""
    from benchmarks.brax_compare import chunk_length

    n = chunk_length(iterations, chunks)
    assert n == expected
    assert iterations % n == 0
    assert iterations == 1 or iterations // n >= 2
