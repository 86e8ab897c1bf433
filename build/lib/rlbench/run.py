"""The command line: ``python -m rlbench.run algo=ppo env=hopper seeds=5 ...`` (hydra overrides;
``rlbench-run`` once installed).

Every command line is composed and checked before anything is created or compiled; a refusal is
one line naming the field, file or directory. A single run claims its directory and trains every
seed in one program (``rlbench.driver``); ``-m`` sweeps go through hydra's launchers, each job
checked up front and a failed job reported without stopping the others.
"""

from __future__ import annotations

import errno
import os
import sys

from rlbench import cli

_FAILED_JOBS: list[str] = []


def configure_process(run_cfg) -> None:
    """Process-wide settings, before any device is touched: multi-host start-up, deterministic
    GPU kernels (XLA flags are read when the backend starts), matmul precision."""
    import jax

    from rlbench.parallel import maybe_initialize_distributed
    from rlbench.provenance import git_revision

    git_revision()  # the code this process imported, whatever is committed while it runs
    flag = "--xla_gpu_deterministic_ops=true"
    flags = os.environ.get("XLA_FLAGS", "")
    if run_cfg.deterministic and flag not in flags:
        os.environ["XLA_FLAGS"] = f"{flags} {flag}".strip()
    maybe_initialize_distributed()  # multi-host jobs only
    jax.config.update("jax_default_matmul_precision", run_cfg.matmul_precision)


def command_of(argv: list[str]) -> str:
    return " ".join(["python -m rlbench.run", *argv])


def run_one(run_cfg, algo_cfg, run_dir: str, default_name: bool, command: str, resume=False):
    """Claim ``run_dir`` (a new directory, or the run's own to resume), train, release. Nothing
    is left behind by a run refused before it wrote anything. -> (summary, the directory used:
    a taken default name gets a suffix)."""
    from rlbench.console import quiet

    quiet()  # imports JAX and MuJoCo with their start-up noise filtered
    from rlbench import driver, rundir
    from rlbench.console import Console
    from rlbench.parallel import is_main_process

    configure_process(run_cfg)
    prepared = driver.prepare(run_cfg, algo_cfg)  # devices and memory: refused before claiming
    main = is_main_process()
    claim = None
    if main:
        claim = (
            rundir.claim_existing(run_dir) if resume else rundir.claim_new(run_dir, default_name)
        )
        run_dir = claim.path
    console = Console(os.path.join(run_dir, "run.log"), enabled=main)
    try:
        summary = driver.execute(
            run_cfg, algo_cfg, run_dir, console, resume, command, prepared=prepared
        )
    except BaseException:
        if claim:
            claim.release(keep=resume)
        raise
    if claim:
        claim.release()
    return summary, run_dir


def single(argv: list[str]) -> None:
    overrides = cli.task_overrides(argv)
    resume = [o.split("=", 1)[1] for o in overrides if o.startswith("resume=")]
    if resume and resume[0]:
        return resume_run(resume[0], [o for o in overrides if not o.startswith("resume=")], argv)
    run_cfg, algo_cfg, _ = cli.build(overrides)  # checked before JAX is even imported
    hydra_overrides = [a for a in argv if a.startswith("hydra.")]
    run_dir = str(cli.compose(overrides + hydra_overrides, with_hydra=True).hydra.run.dir)
    default_name = not any(a.startswith("hydra.run.dir=") for a in hydra_overrides)
    run_one(run_cfg, algo_cfg, run_dir, default_name, command_of(argv))


def resume_run(path: str, overrides: list[str], argv: list[str]) -> None:
    """``resume=RUN [total_steps=N]``: continue a run as it was configured, or extend it."""
    from rlbench import checkpoint, results
    from rlbench.config import ConfigError, build_configs

    path = os.path.normpath(path)
    other = [o for o in overrides if not o.startswith("total_steps=")]
    if other:
        raise cli.CommandLineError(
            f"{other[0].split('=')[0]}: resume= continues a run as configured; only "
            "total_steps= may be given with it (to extend the run)"
        )
    d = results.read_config(path)
    if overrides:
        value = overrides[-1].split("=", 1)[1].replace("_", "")
        if not value.isdigit():
            raise cli.CommandLineError(f"total_steps must be an integer; got {value!r}")
        d["algo"]["total_steps"] = int(value)
    try:
        run_cfg, algo_cfg = build_configs(d)
    except ConfigError as e:
        raise cli.CommandLineError(f"{path}/config.yaml: {e}") from None
    latest = checkpoint.latest(os.path.join(path, "checkpoint"))
    done = int(os.path.basename(latest)[5:]) if latest else 0
    total = algo_cfg.num_iterations
    if done > total:
        raise cli.CommandLineError(
            f"total_steps={algo_cfg.total_steps} is {total} iterations; the run has done {done} "
            f"({done * algo_cfg.steps_per_iteration:,} steps); give at least that to extend it"
        )
    if latest and done == total and os.path.exists(os.path.join(path, "summary.json")):
        print(f"rlbench: {path} is complete ({done} iterations); total_steps= extends it")
        return
    if overrides:
        from rlbench.config import config_dict

        with open(os.path.join(path, "config.yaml")) as f:
            head = f.readline()
        command = head[len(results.COMMAND_PREFIX) :].strip() if head.startswith("#") else ""
        results.write_config(path, results.config_yaml(config_dict(run_cfg, algo_cfg)), command)
    run_one(run_cfg, algo_cfg, path, False, command_of(argv), resume=True)


def sweep(argv: list[str]) -> None:
    """``-m``: every combination checked first; then hydra launches them."""
    overrides = cli.task_overrides(argv)
    if any(o.startswith("resume=") for o in overrides):
        raise cli.CommandLineError("resume= continues one run; it cannot be part of a -m sweep")
    jobs = cli.split_sweep(overrides)
    errors, settings = [], set()
    for job in jobs:
        try:
            run_cfg, _, _ = cli.build(job)
            settings.add((run_cfg.deterministic, run_cfg.matmul_precision))
        except cli.CommandLineError as e:
            errors.append(f"invalid configuration in job [{' '.join(job)}]: {e}")
    if errors:
        for e in errors:
            print(f"rlbench: {e}", file=sys.stderr)
        sys.exit(2)
    if len(settings) > 1:
        raise cli.CommandLineError(
            "deterministic and matmul_precision hold for a whole process: give every job of a "
            "sweep the same values"
        )
    hydra_main(argv)
    if _FAILED_JOBS:
        print(f"rlbench: {len(_FAILED_JOBS)} of {len(jobs)} jobs failed:", file=sys.stderr)
        for line in _FAILED_JOBS:
            print(f"  {line}", file=sys.stderr)
        sys.exit(1)


def _sweep_job(cfg) -> None:
    """One job of a hydra sweep: its failure is reported and the sweep goes on."""
    from hydra.core.hydra_config import HydraConfig

    from rlbench.config import build_configs

    hc = HydraConfig.get()
    label = f"job {hc.job.num} [{' '.join(hc.overrides.task)}]"
    try:
        run_cfg, algo_cfg = build_configs(cli.as_dict(cfg))
        run_one(run_cfg, algo_cfg, hc.runtime.output_dir, True, command_of(sys.argv[1:]))
    except Exception as e:  # noqa: BLE001 - reported; the other jobs still run
        message = describe(e) or f"{type(e).__name__}: {cli.first_line(e)}"
        print(f"rlbench: {label} failed: {message}", file=sys.stderr)
        _FAILED_JOBS.append(f"{label}: {message}")


def hydra_main(argv: list[str]) -> None:
    import hydra

    cli.register()
    sys.argv = [sys.argv[0], *argv]
    hydra.main(config_path=cli.CONFIG_PATH, config_name="config", version_base=None)(_sweep_job)()


def describe(e: BaseException) -> str | None:
    """One line for an error a user can act on (None for anything else: a bug, shown whole)."""
    from rlbench.config import ConfigError
    from rlbench.results import RunFileError
    from rlbench.rundir import RunDirError

    if isinstance(e, OSError) and e.errno == errno.ENOSPC:
        name = f" writing {e.filename}" if getattr(e, "filename", None) else ""
        return f"disk full{name}; files already written and the last complete checkpoint are intact"
    if isinstance(e, cli.CommandLineError | ConfigError):
        return f"invalid configuration: {e}"
    if isinstance(e, RunFileError | RunDirError):
        return str(e)
    return None


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        if any(a.split("=")[0] in cli.HYDRA_FLAGS for a in argv):
            return hydra_main(argv)
        if "-m" in argv or "--multirun" in argv:
            return sweep(argv)
        return single(argv)
    except KeyboardInterrupt:
        cli.fail("interrupted; files already written and the last checkpoint are intact", 130)
    except Exception as e:
        message = describe(e)
        if message is None:
            raise
        cli.fail(message, 1 if isinstance(e, OSError) else 2)


if __name__ == "__main__":
    main()
