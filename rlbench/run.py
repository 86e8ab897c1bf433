"""The command line: ``python -m rlbench.run algo=ppo env=hopper seeds=5 ...`` (hydra overrides).

Hydra stops at this file's edge: the composed config becomes typed frozen dataclasses (checked
before anything compiles), then all seeds train in one vmapped program, chunk by chunk, with
progress, checkpoints and atomically written results in the run directory.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import signal
import subprocess
import sys
import time
from datetime import UTC, datetime

CONFIG_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "configs")
RUN_KEYS = ("seeds", "seed", "chunk_iterations", "checkpoint_every", "out_dir", "devices")


def build_configs(d: dict):
    """A resolved config dict (as hydra composes it) -> (RunConfig, algorithm config).

    Raises ConfigError naming the field and what is allowed.
    """
    from rlbench.config import ALGO_CONFIGS, ALGOS, ConfigError, EnvConfig, RunConfig, require

    d = dict(d)
    algo = dict(d.pop("algo", None) or {})
    name = algo.pop("name", None)
    require(name in ALGOS, "algo", f"one of {list(ALGOS)}", name)
    cls = ALGO_CONFIGS[name]
    allowed = [f.name for f in dataclasses.fields(cls)]
    for key in algo:
        if key not in allowed:
            raise ConfigError(f"algo.{key} is not an option of algo={name}; allowed: {allowed}")
    for key in ("actor_hidden", "critic_hidden"):
        if isinstance(algo.get(key), list):
            algo[key] = tuple(algo[key])
    if name in ("ppo", "ppo_base"):
        want = "base" if name == "ppo_base" else "gae"
        require(
            algo.get("variant", want) == want,
            "algo.variant",
            f"{want!r} for algo={name}",
            algo.get("variant"),
        )
    env = dict(d.pop("env", None) or {})
    env_allowed = [f.name for f in dataclasses.fields(EnvConfig)]
    for key in env:
        if key not in env_allowed:
            raise ConfigError(f"env.{key} is not an option; allowed: {env_allowed}")
    env_cfg = EnvConfig(**env)
    algo_cfg = cls(**algo)
    run_cfg = RunConfig(algo=name, env=env_cfg, **{k: d[k] for k in RUN_KEYS if k in d})
    return run_cfg, algo_cfg


def _versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": sys.version.split()[0]}
    for pkg in ("jax", "jaxlib", "brax", "mujoco", "mujoco-mjx", "flax", "optax", "gymnasium"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = None
    return out


@functools.cache
def _git_revision() -> str:
    """The checkout's commit when this process first asked (``main`` asks at start-up, so a run
    names the code it imported, not a commit made while it ran); ``RLBENCH_GIT_REVISION`` wins
    (a copied checkout, such as the GPU host's, can carry a stale ``.git``)."""
    if os.environ.get("RLBENCH_GIT_REVISION"):
        return os.environ["RLBENCH_GIT_REVISION"]
    try:
        return (
            subprocess.run(
                ["git", "rev-parse", "HEAD"],
                cwd=os.path.dirname(CONFIG_DIR),
                capture_output=True,
                text=True,
                timeout=5,
            ).stdout.strip()
            or "unknown"
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def first_chunk_message(compile_s: float, chunk_s: float, chunk_iters: int, remaining: int) -> str:
    """The line printed after this process's first chunk: its own compile time and the remaining
    iterations at its own first chunk's pace. A resumed run's recorded wall-clock includes the
    earlier processes' seconds, and dividing those by one chunk's iterations once promised 98 min
    for about 15 min of work (call Q's study SAC Hopper, session 14)."""
    eta = chunk_s / chunk_iters * remaining
    return (
        f"[rlbench] compiled in {compile_s:.0f} s; estimated time for the remaining "
        f"{remaining} iterations: {eta / 60:.1f} min"
    )


def auto_chunk(iterations: int, chunks: int = 20) -> int:
    """Iterations per compiled chunk where ``chunk_iterations=0``: the longest that divides
    ``iterations`` into ``chunks`` to ``4 * chunks`` equal chunks, so that every chunk is one
    compiled program (a shorter last chunk is a second program: ~55 s of compiling for study PPO
    on an H200) and a stop request waits no longer than with ``chunks`` chunks;
    ``ceil(iterations / chunks)`` where no divisor fits."""
    fits = [
        d
        for d in range(1, iterations + 1)
        if iterations % d == 0 and chunks <= iterations // d <= 4 * chunks
    ]
    return max(fits) if fits else max(1, math.ceil(iterations / chunks))


class _StopFlag:
    """Ctrl-C or SIGTERM: finish the chunk in flight, write everything, then stop."""

    def __init__(self):
        self.stop = False

    def __call__(self, signum, frame):
        if self.stop:  # a second Ctrl-C means now
            raise KeyboardInterrupt
        self.stop = True
        print("\n[rlbench] stopping after the current chunk (again to abort)", file=sys.stderr)


def execute(run_cfg, algo_cfg, run_dir: str, resume: bool = False, argv=None) -> dict:
    """Train every seed of one configuration and write the run directory. Returns the summary."""
    import jax
    import numpy as np

    from rlbench import checkpoint, envs, results
    from rlbench.algos import module_for
    from rlbench.config import ConfigError
    from rlbench.parallel import (
        SeedSharding,
        device_memory_bytes,
        device_summary,
        is_main_process,
        over_seeds,
        seed_keys,
        to_host,
    )

    try:
        placement = SeedSharding.create(run_cfg.devices, run_cfg.seeds)
    except ValueError as e:
        raise ConfigError(str(e)) from None
    main_process = is_main_process()
    os.makedirs(run_dir, exist_ok=True)
    algo_mod = module_for(run_cfg.algo)
    env_cfg = run_cfg.env
    env = envs.TrainEnv(
        envs.make(
            env_cfg.name,
            env_cfg.model,
            env_cfg.solver_iterations or None,
            env_cfg.ls_iterations or None,
        ),
        env_cfg.episode_length,
    )
    if run_cfg.algo == "sac":
        seeds_per_device = run_cfg.seeds // placement.num_devices
        need = algo_mod.memory_bytes(algo_cfg, env, seeds_per_device)
        have = device_memory_bytes()
        if have is not None and need > 0.9 * have:
            per_seed = need / seeds_per_device
            raise ConfigError(
                f"seeds={run_cfg.seeds} x algo.buffer_size={algo_cfg.buffer_size} needs about "
                f"{need / 2**30:.1f} GiB per device ({seeds_per_device} seeds on each of "
                f"{placement.num_devices}) but a device has {have / 2**30:.1f} GiB; at most "
                f"{int(0.9 * have // per_seed)} seeds per device fit at this buffer size"
            )
    device = {**device_summary(), "seed_devices": placement.num_devices}
    total_iters = algo_cfg.num_iterations
    chunk = run_cfg.chunk_iterations or auto_chunk(total_iters)
    print(
        f"[rlbench] {run_cfg.algo} on {env_cfg.name} ({env_cfg.model} model): {run_cfg.seeds} seeds "
        f"x {total_iters * algo_cfg.steps_per_iteration:,} env steps on "
        f"{placement.num_devices} x {device['device_kind']} ({device['platform']}); "
        f"writing {run_dir}",
        file=sys.stderr,
    )
    write = results.atomic_write if main_process else (lambda *a: None)
    write(os.path.join(run_dir, "config.yaml"), config_yaml(run_cfg, algo_cfg))

    keys = placement.put(seed_keys(run_cfg.seed, run_cfg.seeds))
    init = placement.jit(over_seeds(lambda k: algo_mod.init(algo_cfg, env, k)))
    state = init(keys)
    metrics: dict[str, np.ndarray] = {}
    start = 0
    wall = {"compile_seconds": 0.0, "run_seconds": 0.0}
    if resume:
        state, metrics, start, wall = checkpoint.restore(os.path.join(run_dir, "checkpoint"), state)
        state = placement.put(state)
        print(f"[rlbench] resumed at iteration {start}/{total_iters}", file=sys.stderr)

    compiled = {}
    # a resumed run's recorded wall-clock includes the earlier processes' seconds
    compile_before = wall["compile_seconds"]

    def chunk_fn(n):
        if n not in compiled:
            fn = placement.jit(
                over_seeds(algo_mod.make_chunk(algo_cfg, env, n)), num_shared=1, donate=True
            )
            t0 = time.perf_counter()
            compiled[n] = fn.lower(state, 0).compile()
            wall["compile_seconds"] += time.perf_counter() - t0
        return compiled[n]

    flag = _StopFlag()
    old_int = signal.signal(signal.SIGINT, flag)
    old_term = signal.signal(signal.SIGTERM, flag)
    writer = _TensorBoard(run_dir, run_cfg.seeds if main_process else 0)
    chunks_done = 0
    try:
        while start < total_iters and not flag.stop:
            n = min(chunk, total_iters - start)
            fn = chunk_fn(n)
            t0 = time.perf_counter()
            state, m = fn(state, start)
            m = to_host(jax.block_until_ready(m))
            spent = time.perf_counter() - t0
            # wall-clock at the end of each iteration, spread evenly over the chunk
            m["wall_seconds"] = np.broadcast_to(
                wall["run_seconds"] + spent * np.arange(1, n + 1) / n, m["env_steps"].shape
            ).copy()
            wall["run_seconds"] += spent
            writer.add(m, start)
            metrics = {
                k: np.concatenate([metrics[k], v], 1) if k in metrics else v for k, v in m.items()
            }
            start += n
            chunks_done += 1
            if chunks_done == 1 and start < total_iters:
                print(
                    first_chunk_message(
                        wall["compile_seconds"] - compile_before, spent, n, total_iters - start
                    ),
                    file=sys.stderr,
                )
            if main_process:
                _progress(run_cfg, algo_cfg, start, total_iters, wall["run_seconds"])
            write(
                os.path.join(run_dir, "metrics.csv"),
                results.metrics_csv(results.mask_diverged(metrics)),
            )
            last = start >= total_iters
            every = run_cfg.checkpoint_every
            if last or flag.stop or (every and chunks_done % every == 0):
                checkpoint.save(os.path.join(run_dir, "checkpoint"), state, metrics, start, wall)
                policy = to_host(algo_mod.policy_of(state))  # collective: every process
                if main_process:
                    results.write_policy(run_dir, policy)
    finally:
        signal.signal(signal.SIGINT, old_int)
        signal.signal(signal.SIGTERM, old_term)
        writer.close()
    print(file=sys.stderr)
    summary = _summary(run_cfg, algo_cfg, metrics, start, total_iters, wall, device, argv)
    if main_process:
        results.write_json(os.path.join(run_dir, "summary.json"), summary)
    print(
        f"[rlbench] final return {summary['final_return_mean']:.1f} ± "
        f"{summary['final_return_std']:.1f} over {run_cfg.seeds} seeds; "
        f"{summary['env_steps_per_second']:,.0f} env steps/s; compile {wall['compile_seconds']:.1f} s, "
        f"run {wall['run_seconds']:.1f} s",
        file=sys.stderr,
    )
    return summary


def config_yaml(run_cfg, algo_cfg) -> str:
    """The resolved configuration as a run directory's config.yaml (what resume= reads back)."""
    import yaml

    return yaml.safe_dump(
        {
            "algo": {"name": run_cfg.algo, **_plain(dataclasses.asdict(algo_cfg))},
            "env": dataclasses.asdict(run_cfg.env),
            **{k: getattr(run_cfg, k) for k in RUN_KEYS},
        },
        sort_keys=False,
    )


def _plain(d: dict) -> dict:
    return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}


def _progress(run_cfg, algo_cfg, done, total, seconds):
    steps = done * algo_cfg.steps_per_iteration
    rate = steps * run_cfg.seeds / max(seconds, 1e-9)
    left = (total - done) * algo_cfg.steps_per_iteration * run_cfg.seeds / max(rate, 1e-9)
    bar = "#" * int(30 * done / total)
    end = "\r" if sys.stderr.isatty() else "\n"
    print(
        f"[{bar:<30}] iter {done}/{total} | {steps:,} steps/seed | {rate:,.0f} env steps/s "
        f"| {left / 60:.1f} min left",
        end=end,
        file=sys.stderr,
        flush=True,
    )


def _summary(run_cfg, algo_cfg, metrics, done, total, wall, device, argv) -> dict:
    import numpy as np

    from rlbench import results

    masked = results.mask_diverged(metrics)
    final = results.final_returns(masked)
    diverged = np.asarray(metrics["diverged"]).astype(bool)
    first_div = [int(np.argmax(row)) if row.any() else None for row in diverged]
    steps_per_seed = done * algo_cfg.steps_per_iteration
    finite = final[np.isfinite(final)]
    return {
        "algo": run_cfg.algo,
        "env": run_cfg.env.name,
        "env_model": run_cfg.env.model,
        "seeds": run_cfg.seeds,
        "complete": done >= total,
        "iterations": done,
        "iterations_planned": total,
        "env_steps_per_seed": steps_per_seed,
        "episodes_per_seed": np.asarray(metrics["episodes"])[:, -1].astype(int).tolist(),
        "final_return_per_seed": [None if not np.isfinite(x) else float(x) for x in final],
        "final_return_mean": float(finite.mean()) if finite.size else float("nan"),
        "final_return_std": float(finite.std()) if finite.size else float("nan"),
        "diverged_seeds": [i for i, d in enumerate(first_div) if d is not None],
        "diverged_at_iteration": first_div,
        "compile_seconds": wall["compile_seconds"],
        "run_seconds": wall["run_seconds"],
        "env_steps_per_second": steps_per_seed * run_cfg.seeds / max(wall["run_seconds"], 1e-9),
        "device": device,
        "versions": _versions(),
        "git_revision": _git_revision(),
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "command": " ".join(argv or sys.argv),
    }


class _TensorBoard:
    """One TensorBoard run per seed under tb/seed_<i>, x axis = environment steps."""

    def __init__(self, run_dir: str, seeds: int):
        try:
            from tensorboardX import SummaryWriter
        except ImportError:  # optional at run time; results never depend on it
            self.writers = []
            return
        self.writers = [
            SummaryWriter(os.path.join(run_dir, "tb", f"seed_{i}")) for i in range(seeds)
        ]

    def add(self, m: dict, start: int):
        import numpy as np

        for s, w in enumerate(self.writers):
            for i in range(np.asarray(m["env_steps"]).shape[1]):
                step = int(m["env_steps"][s, i])
                for k, v in m.items():
                    x = float(v[s, i])
                    if np.isfinite(x):
                        w.add_scalar(k, x, step)

    def close(self):
        for w in self.writers:
            w.close()


def _hydra_main():
    import hydra
    from omegaconf import OmegaConf

    from rlbench.config import ConfigError

    @hydra.main(config_path=CONFIG_DIR, config_name="config", version_base=None)
    def main(cfg):
        import jax

        from rlbench.parallel import maybe_initialize_distributed

        maybe_initialize_distributed()  # multi-host jobs only; before any device is touched
        _git_revision()  # the code this process imported, whatever is committed while it runs

        jax.config.update("jax_default_matmul_precision", cfg.matmul_precision)
        from hydra.core.hydra_config import HydraConfig

        d = OmegaConf.to_container(cfg, resolve=True)
        resume_dir = d.pop("resume", None)
        d.pop("matmul_precision", None)
        try:
            if resume_dir:
                import yaml

                with open(os.path.join(resume_dir, "config.yaml")) as f:
                    d = yaml.safe_load(f)
            run_cfg, algo_cfg = build_configs(d)
        except (ConfigError, TypeError) as e:
            print(f"rlbench: invalid configuration: {e}", file=sys.stderr)
            sys.exit(2)
        run_dir = resume_dir or HydraConfig.get().runtime.output_dir
        try:
            execute(run_cfg, algo_cfg, run_dir, resume=bool(resume_dir))
        except ConfigError as e:  # raised before anything compiles (devices, memory)
            print(f"rlbench: invalid configuration: {e}", file=sys.stderr)
            sys.exit(2)

    main()


if __name__ == "__main__":
    _hydra_main()
