"""Running one configuration end to end, for every entry point (``rlbench.run``,
``rlbench.study``, the benchmarks): the process's settings, the run directory's claim, the
driver, resuming a run as configured, and the one line a user sees for an error.
"""

from __future__ import annotations

import os

from rlbench.config import hydra as cli
from rlbench.storage import layout


def configure_process(run_cfg) -> None:
    """Process-wide settings, before any device is touched: multi-host start-up, deterministic
    GPU kernels (XLA flags are read when the backend starts), matmul precision."""
    import jax

    from rlbench.core.parallel import maybe_initialize_distributed
    from rlbench.storage.provenance import git_revision

    git_revision()  # the code this process imported, whatever is committed while it runs
    flag = "--xla_gpu_deterministic_ops=true"
    flags = os.environ.get("XLA_FLAGS", "")
    if run_cfg.deterministic and flag not in flags:
        os.environ["XLA_FLAGS"] = f"{flags} {flag}".strip()
    maybe_initialize_distributed()  # multi-host jobs only
    jax.config.update("jax_default_matmul_precision", run_cfg.matmul_precision)


def run_one(run_cfg, algo_cfg, run_dir: str, default_name: bool, command: str, resume=False):
    """Claim ``run_dir`` (a new directory, or the run's own to resume), train, release. Nothing
    is left behind by a run refused before it wrote anything. -> (summary, the directory used:
    a taken default name gets a suffix)."""
    from rlbench.runtime import cache
    from rlbench.runtime.noise import quiet

    quiet()  # imports JAX and MuJoCo with their start-up noise filtered
    cache.enable()
    from rlbench.core.parallel import is_main_process
    from rlbench.runtime.console import Console
    from rlbench.storage import rundir
    from rlbench.training import driver, programs

    configure_process(run_cfg)
    prepared = programs.prepare(run_cfg, algo_cfg)  # devices and memory: refused before claiming
    main = is_main_process()
    claim = None
    if main:
        claim = (
            rundir.claim_existing(run_dir) if resume else rundir.claim_new(run_dir, default_name)
        )
        run_dir = claim.path
    console = Console(os.path.join(run_dir, layout.RUN_LOG), enabled=main)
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


def resume_run(path: str, overrides: list[str], command: str) -> None:
    """``resume=RUN [total_steps=N]``: continue a run as it was configured, or extend it."""
    from rlbench.config import ConfigError, build_configs
    from rlbench.storage import checkpoint, results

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
    latest = checkpoint.latest(os.path.join(path, layout.CHECKPOINT))
    done = int(os.path.basename(latest)[5:]) if latest else 0
    total = algo_cfg.num_iterations
    if done > total:
        raise cli.CommandLineError(
            f"total_steps={algo_cfg.total_steps} is {total} iterations; the run has done {done} "
            f"({done * algo_cfg.steps_per_iteration:,} steps); give at least that to extend it"
        )
    summary = os.path.join(path, layout.SUMMARY)
    if latest and done == total and os.path.exists(summary):
        if results.read_json(summary).get("complete"):
            print(f"rlbench: {path} is complete ({done} iterations); total_steps= extends it")
            return
    if overrides:
        from rlbench.config import config_dict

        with open(os.path.join(path, layout.CONFIG)) as f:
            head = f.readline()
        first = head[len(results.COMMAND_PREFIX) :].strip() if head.startswith("#") else ""
        results.write_config(path, results.config_yaml(config_dict(run_cfg, algo_cfg)), first)
    run_one(run_cfg, algo_cfg, path, False, command, resume=True)
