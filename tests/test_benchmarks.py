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
    assert all(r["rk4"] == "rolled" for r in rows)  # the default: rlbench's own RK4 step
    assert "| env | model | solver | rk4 | batch |" in out.stdout


def test_physics_solver_spec():
    sys.path.insert(0, ROOT)
    from benchmarks.physics import parse_solver

    assert parse_solver("default") == (None, None)
    assert parse_solver("4x8") == (4, 8)
    with pytest.raises(SystemExit, match="--solvers"):
        parse_solver("four")


def _drive(args, tmp_path, check=True):
    return _run([os.path.join(ROOT, "benchmarks", "gpu", "drive.py"), *args], tmp_path, check)


@pytest.mark.xdist_group("drive")
def test_driver_runs_a_plan_then_keeps_and_resumes_in_a_second_call(tmp_path):
    """The small plan's two probe runs and one script complete; a second call on the same work
    directory keeps what is complete and resumes a run an earlier call's budget stopped (its
    summary says incomplete and its checkpoint is there); the results are packed without
    checkpoints."""
    import tarfile

    work, out = tmp_path / "w", tmp_path / "out"
    plan = os.path.join(ROOT, "benchmarks", "plans", "small.toml")
    _drive([plan, "--work", str(work), "--out", str(out)], tmp_path)
    first = json.loads((out / "drive_small.json").read_text())
    assert [s["status"] for s in first["steps"]] == ["complete"] * 3, first["steps"]
    summary_path = work / "probe_sac" / "summary.json"
    summary = json.loads(summary_path.read_text())
    summary["complete"] = False
    summary_path.write_text(json.dumps(summary))
    _drive([plan, "--work", str(work), "--out", str(out)], tmp_path)
    second = json.loads((out / "drive_small.json").read_text())
    ppo, sac, script = second["steps"]
    assert ppo["status"] == script["status"] == "complete in an earlier call"
    assert sac["resumed"] and sac["returncode"] == 0 and sac["status"] == "complete"
    assert "resume=" in sac["command"]
    names = tarfile.open(out / "drive_small.tgz").getnames()
    assert any(n.endswith("probe_ppo/summary.json") for n in names)
    assert not any("checkpoint" in n.split("/") for n in names)


def test_driver_refuses_a_bad_plan_naming_the_step(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[step]]\nkind = "run"\nname = "x"\n')
    out = _drive([str(bad), "--work", str(tmp_path / "w")], tmp_path, check=False)
    assert out.returncode != 0 and "step 1 needs" in out.stderr and "overrides" in out.stderr
    out = _drive([str(bad), "--only", "nothing"], tmp_path, check=False)
    assert out.returncode != 0
    bad.write_text('at_once = 0\n[[step]]\nkind = "script"\nname = "x"\ncmd = "true"\n')
    out = _drive([str(bad), "--work", str(tmp_path / "w")], tmp_path, check=False)
    assert out.returncode != 0 and "at_once must be" in out.stderr


@pytest.mark.parametrize(
    "plan",
    [
        "sac_speed",
        "determinism",
        "studies",
        "speed",
        "small",
        "learning",
        "suite",
        "sac_hopper",
        "fast_sac",
        "fast_sac_hopper",
        "sweep_cost",
        "critical",
        "compile",
    ],
)
def test_every_plan_composes(plan):
    """Each plan's runs and studies are valid command lines of rlbench.run and rlbench.study."""
    sys.path.insert(0, ROOT)
    from benchmarks.gpu.drive import read_plan
    from rlbench.config import hydra as cli
    from rlbench.studies import plan as study

    for step in read_plan(os.path.join(ROOT, "benchmarks", "plans", f"{plan}.toml"))["step"]:
        if step["kind"] == "run":
            cli.build(step["overrides"])
        elif step["kind"] == "study":
            own, extra = study.parse(step["args"])
            study.check(study.make_plan(own, extra))


def test_sac_speed_small(tmp_path):
    """Every part of the SAC speed benchmark at probe size: updates per variant, a run through
    rlbench's driver, and Brax's sac.train beside rlbench's at the same steps; a variant XLA
    refuses (a tensor-core dot algorithm on the CPU) records its error and the next one runs."""
    path = tmp_path / "sac_speed.json"
    variants = "tf32x3:algo.update_precision=TF32_TF32_F32_X3;block:algo.block_sampling=true,algo.update_unroll=2"
    _run(
        [os.path.join(ROOT, "benchmarks", "sac_speed.py"), "--small", "--variants", variants]
        + ["--train-variant", "algo.block_sampling=true", "--out", str(path)],
        tmp_path,
    )
    record = json.loads(path.read_text())
    assert record["device"] and record["command"] and record["git_revision"] and record["date"]
    rows = {r["part"] + ":" + r.get("variant", ""): r for r in record["rows"]}
    assert rows["updates:block"]["us_per_update"] > 0
    assert "not supported" in rows["updates:tf32x3"]["error"]
    assert "us_per_update" not in rows["updates:tf32x3"]
    for row in record["rows"]:  # each row names the process that measured it
        assert row["command"] and row["git_revision"] and "xla_flags" in row
    train, brax = rows["train:"], rows["brax:"]
    assert train["rlbench_train_s"] > 0 and train["env_steps_per_seed"] == 1200
    assert brax["brax_train_s"] > 0 and brax["ratio"] == brax["rlbench_s"] / brax["brax_train_s"]


def test_a_gpu_trace_is_counted_per_kernel_and_per_xla_op(tmp_path):
    """sac_speed.py's trace reader on a perfetto trace as jax.profiler writes it for a GPU: only
    the GPU's stream events count, copies apart; each XLA op's launches and microseconds are
    summed per kernel, longest first, and divided per update; a command buffer (one op holding a
    loop body's kernels) lists each of its kernels."""
    import gzip

    sys.path.insert(0, ROOT)
    from benchmarks.sac_speed import count_kernels, per_update

    gpu, host = 1, 2

    def kernel(name, dur, op=None, tid=7, pid=gpu):
        return {
            "ph": "X",
            "pid": pid,
            "tid": tid,
            "name": name,
            "dur": dur,
            "ts": 0,
            "args": {"hlo_op": op} if op else {},
        }

    events = [
        {"name": "process_name", "pid": gpu, "args": {"name": "/device:GPU:0"}},
        {"name": "process_name", "pid": host, "args": {"name": "/host:CPU"}},
        {"name": "thread_name", "pid": gpu, "tid": 7, "args": {"name": "Stream #13(Compute)"}},
        {"name": "thread_name", "pid": gpu, "tid": 8, "args": {"name": "XLA Ops"}},
        {"name": "thread_name", "pid": host, "tid": 9, "args": {"name": "Stream #1"}},
    ]
    for _ in range(2):  # two updates
        events += [
            kernel("sm90_xmma_gemm_f32f32", 5.0, "dot.3"),
            kernel("sm90_xmma_gemm_f32f32", 3.0, "dot.7"),
            kernel("loop_add_fusion", 1.0, "fusion.2"),
            kernel("loop_add_fusion", 1.0, "fusion.2", tid=8),  # not a stream: an op span
            kernel("Memcpy DtoD", 2.0),
            kernel("cpu_kernel", 9.0, "dot.3", tid=9, pid=host),  # not the GPU
            kernel("input_concatenate_fusion", 0.75, "command_buffer_4"),
            kernel("gemm_relu_fusion", 1.5, "command_buffer_4"),
        ]
    events.append(kernel("unnamed_kernel", 0.5))
    d = tmp_path / "plugins" / "profile" / "run"
    d.mkdir(parents=True)
    with gzip.open(d / "perfetto_trace.json.gz", "wt") as f:
        json.dump({"traceEvents": events}, f)
    k = count_kernels(str(tmp_path))
    assert (k["kernels"], k["copies"], k["kernel_us"]) == (11, 2, 23.0)
    assert [(x["op"], x["kernel"], x["launches"], x["us"]) for x in k["by_op"]] == [
        ("dot.3", "sm90_xmma_gemm_f32f32", 2, 10.0),
        ("dot.7", "sm90_xmma_gemm_f32f32", 2, 6.0),
        ("command_buffer_4", "gemm_relu_fusion", 2, 3.0),
        ("fusion.2", "loop_add_fusion", 2, 2.0),
        ("command_buffer_4", "input_concatenate_fusion", 2, 1.5),
        ("unnamed_kernel", "unnamed_kernel", 1, 0.5),
    ]
    rows = per_update(k["by_op"], 2, top=2)
    assert rows == [
        {
            "op": "dot.3",
            "kernel": "sm90_xmma_gemm_f32f32",
            "launches_per_update": 1.0,
            "us_per_update": 5.0,
        },
        {
            "op": "dot.7",
            "kernel": "sm90_xmma_gemm_f32f32",
            "launches_per_update": 1.0,
            "us_per_update": 3.0,
        },
    ]
    assert count_kernels(str(tmp_path / "nothing"))["by_op"] is None


def test_the_driver_packs_checkpoints_only_when_asked(tmp_path):
    """drive.py's archive leaves out TensorBoard files and locks, and a run's checkpoint unless
    --keep-checkpoints (a step that a later machine resumes from the archive)."""
    import tarfile

    sys.path.insert(0, ROOT)
    from benchmarks.gpu.drive import pack

    run = tmp_path / "work" / "step"
    for rel in ("config.yaml", "summary.json", "checkpoint/state.msgpack", "tb/events", ".lock"):
        (run / rel).parent.mkdir(parents=True, exist_ok=True)
        (run / rel).write_text(rel)
    kept = {}
    for flag in (False, True):
        archive = tmp_path / f"drive_{flag}.tgz"
        pack(str(tmp_path / "work"), str(archive), checkpoints=flag)
        with tarfile.open(archive) as tar:
            kept[flag] = {m.name for m in tar.getmembers() if m.isfile()}
    assert kept[False] == {"./step/config.yaml", "./step/summary.json"}
    assert kept[True] == kept[False] | {"./step/checkpoint/state.msgpack"}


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
    assert record["visible"] == 2
    rows = record["results"]
    assert [(r["mode"], r["devices"], r["seeds"]) for r in rows] == [
        ("weak", 1, 1),
        ("weak", 2, 2),
        ("strong", 1, 2),
        ("strong", 2, 2),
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


def test_init_under_load_small(tmp_path):
    path = tmp_path / "init.json"
    script = os.path.join(ROOT, "benchmarks", "init_under_load.py")
    args = ["--calls", "3", "--load", "0", "--timeout", "240", "--out", str(path)]
    _run([script, *args, "--variants", "rlbench,control"], tmp_path)
    record = json.loads(path.read_text())
    assert record["load_processes"] == 0 and record["command"].startswith("python")
    rows = record["results"]
    assert [r["variant"] for r in rows] == ["rlbench", "control"]
    assert all(not r["hung"] and r["calls"] == 3 and 0 < r["median_s"] <= r["max_s"] for r in rows)
    # rlbench's one thread, unless this test process was given a count of its own
    assert rows[0]["openblas_threads"] == os.environ.get("OPENBLAS_NUM_THREADS", "1")
    bad = _run([script, "--variants", "rlbench,nope"], tmp_path, check=False)
    assert bad.returncode == 2 and "--variants: nope; allowed: rlbench," in bad.stderr


def test_compile_time_variants_are_named_flags():
    from benchmarks import compile_time

    assert compile_time.parse_variants("default:;a0:--xla_gpu_autotune_level=0") == [
        ("default", ""),
        ("a0", "--xla_gpu_autotune_level=0"),
    ]
    with pytest.raises(SystemExit, match="--variants: 'nocolon' is not name:flags"):
        compile_time.parse_variants("nocolon")
    with pytest.raises(SystemExit, match="--presets nope: "):
        compile_time.main(["--presets", "nope", "--out", "/nonexistent/compile.json"])
    with pytest.raises(SystemExit, match="--presets quick env.rk4=bad: env.rk4 must be one of"):
        compile_time.main(["--presets", "quick", "--overrides", "env.rk4=bad"])


def test_compile_time_compiles_a_studys_runs_as_the_study_sets_them():
    import argparse

    from benchmarks import compile_time
    from rlbench.studies import plan

    args = argparse.Namespace(
        study="paper", runs="sac_hopper", small=False, overrides=["env.rk4=mjx"]
    )
    expected = plan.make_plan({"study": "paper"}, []).runs["sac_hopper"]
    assert "seeds=10" in expected and "experiment=tuned_sac_hopper" in expected
    assert compile_time.configurations(args) == [("paper/sac_hopper", [*expected, "env.rk4=mjx"])]
    with pytest.raises(SystemExit, match="--runs: 'nope' is not a run of study quick"):
        compile_time.main(["--study", "quick", "--runs", "nope"])
    with pytest.raises(SystemExit, match="--study nostudy: study=nostudy is not a study"):
        compile_time.main(["--study", "nostudy"])
