"""The command line: ``python -m rlbench.run algo=ppo env=hopper seeds=5 ...`` (hydra overrides;
``rlbench-run`` once installed).

Every command line is composed and checked before anything is created or compiled; a refusal is
one line naming the field, file or directory. A single run claims its directory and trains every
seed in one program (``rlbench.training.driver``); ``-m`` sweeps go through hydra's launchers, each job
checked up front and a failed job reported without stopping the others.
"""

from __future__ import annotations

import os
import sys

from rlbench.config import hydra as cli
from rlbench.runtime import entry
from rlbench.training import launch

_FAILED_JOBS: list[str] = []


def command_of(argv: list[str]) -> str:
    return " ".join(["python -m rlbench.run", *argv])


def single(argv: list[str]) -> None:
    overrides = cli.task_overrides(argv)
    resume = [o.split("=", 1)[1] for o in overrides if o.startswith("resume=")]
    if resume and resume[0]:
        rest = [o for o in overrides if not o.startswith("resume=")]
        return launch.resume_run(resume[0], rest, command_of(argv))
    run_cfg, algo_cfg, _ = cli.build(overrides)  # checked before JAX is even imported
    hydra_overrides = [a for a in argv if a.startswith("hydra.")]
    run_dir = str(cli.compose(overrides + hydra_overrides, with_hydra=True).hydra.run.dir)
    default_name = not any(a.startswith("hydra.run.dir=") for a in hydra_overrides)
    launch.run_one(run_cfg, algo_cfg, run_dir, default_name, command_of(argv))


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
        launch.run_one(run_cfg, algo_cfg, hc.runtime.output_dir, True, command_of(sys.argv[1:]))
    except Exception as e:  # noqa: BLE001 - reported; the other jobs still run
        run_dir = hc.runtime.output_dir
        if os.path.isdir(run_dir) and not os.listdir(run_dir):
            os.rmdir(run_dir)  # hydra made it for this job, which wrote nothing
        message = entry.describe(e) or f"{type(e).__name__}: {cli.first_line(e)}"
        print(f"rlbench: {label} failed: {message}", file=sys.stderr)
        _FAILED_JOBS.append(f"{label}: {message}")


def hydra_main(argv: list[str]) -> None:
    import hydra

    cli.register()
    sys.argv = [sys.argv[0], *argv]
    hydra.main(config_path=cli.CONFIG_PATH, config_name="config", version_base=None)(_sweep_job)()


def dispatch(argv: list[str]) -> None:
    if any(a.split("=")[0] in cli.HYDRA_FLAGS for a in argv):
        return hydra_main(argv)
    if "-m" in argv or "--multirun" in argv:
        return sweep(argv)
    return single(argv)


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    done = "interrupted; files already written and the last checkpoint are intact"
    entry.run(dispatch, argv, interrupted=done)


if __name__ == "__main__":
    main()
