"""The command line: ``python -m rlbench.run algo=ppo env=hopper seeds=5 ...`` (hydra overrides).

Hydra stops at this file's edge: the composed config becomes typed frozen dataclasses (checked
before anything compiles), then all seeds train in one vmapped program, chunk by chunk, with
progress, checkpoints and atomically written results in the run directory.
"""

from __future__ import annotations

import contextlib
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
    from rlbench import checkpoint, envs, results
    from rlbench.algos import module_for
    from rlbench.config import ConfigError
    from rlbench.parallel import (
        SeedSharding,
        device_summary,
        is_main_process,
        over_seeds,
        seed_keys,
    )

    try:
        placement = SeedSharding.create(run_cfg.devices, run_cfg.seeds)
    except ValueError as e:
        raise ConfigError(str(e)) from None
    main_process = is_main_process()
    os.makedirs(run_dir, exist_ok=True)
    algo_mod = module_for(run_cfg.algo)
    env = envs.from_config(run_cfg.env)
    check_memory(run_cfg, algo_cfg, algo_mod, env, placement.num_devices)
    device = {**device_summary(), "seed_devices": placement.num_devices}
    total_iters = algo_cfg.num_iterations
    env_cfg = run_cfg.env
    print(
        f"[rlbench] {run_cfg.algo} on {env_cfg.name} ({env_cfg.model} model): {run_cfg.seeds} seeds "
        f"x {total_iters * algo_cfg.steps_per_iteration:,} env steps on "
        f"{placement.num_devices} x {device['device_kind']} ({device['platform']}); "
        f"writing {run_dir}",
        file=sys.stderr,
    )
    outputs = _Outputs(run_dir, main_process, run_cfg.checkpoint_every, algo_mod.policy_of)
    outputs.write("config.yaml", config_yaml(run_cfg, algo_cfg))

    keys = placement.put(seed_keys(run_cfg.seed, run_cfg.seeds))
    init = placement.jit(over_seeds(lambda k: algo_mod.init(algo_cfg, env, k)))
    state = init(keys)
    run = _RunRecord(metrics={}, start=0, wall={"compile_seconds": 0.0, "run_seconds": 0.0})
    if resume:
        state, run.metrics, run.start, run.wall = checkpoint.restore(
            os.path.join(run_dir, "checkpoint"), state
        )
        state = placement.put(state)
        print(f"[rlbench] resumed at iteration {run.start}/{total_iters}", file=sys.stderr)
    chunks = _Chunks(placement, algo_mod.make_chunk, algo_cfg, env, run.wall)
    writer = _TensorBoard(run_dir, run_cfg.seeds if main_process else 0)
    try:
        with _stop_requests() as flag:
            _train(state, run, chunks, outputs, writer, flag, run_cfg, algo_cfg)
    finally:
        writer.close()
    print(file=sys.stderr)
    summary = _summary(
        run_cfg, algo_cfg, run.metrics, run.start, total_iters, run.wall, device, argv
    )
    if main_process:
        results.write_json(os.path.join(run_dir, "summary.json"), summary)
    print(
        f"[rlbench] final return {summary['final_return_mean']:.1f} ± "
        f"{summary['final_return_std']:.1f} over {run_cfg.seeds} seeds; "
        f"{summary['env_steps_per_second']:,.0f} env steps/s; "
        f"compile {run.wall['compile_seconds']:.1f} s, run {run.wall['run_seconds']:.1f} s",
        file=sys.stderr,
    )
    return summary


def check_memory(run_cfg, algo_cfg, algo_mod, env, num_devices: int) -> None:
    """Refuse, before anything compiles, a SAC run whose replay buffers and networks would not fit
    in 90% of one device's memory, naming seeds, capacity and how many seeds would fit. Devices
    that report no memory size (CPUs) are not checked; PPO keeps no buffer."""
    from rlbench.config import ConfigError
    from rlbench.parallel import device_memory_bytes

    if run_cfg.algo != "sac":
        return
    seeds_per_device = run_cfg.seeds // num_devices
    need = algo_mod.memory_bytes(algo_cfg, env, seeds_per_device)
    have = device_memory_bytes()
    if have is not None and need > 0.9 * have:
        per_seed = need / seeds_per_device
        raise ConfigError(
            f"seeds={run_cfg.seeds} x algo.buffer_size={algo_cfg.buffer_size} needs about "
            f"{need / 2**30:.1f} GiB per device ({seeds_per_device} seeds on each of "
            f"{num_devices}) but a device has {have / 2**30:.1f} GiB; at most "
            f"{int(0.9 * have // per_seed)} seeds per device fit at this buffer size"
        )


@dataclasses.dataclass
class _RunRecord:
    """Where a run stands: the metrics so far (``[seed, iteration]`` arrays), the next iteration,
    and its compile and run seconds (a resumed run's include the earlier processes')."""

    metrics: dict
    start: int
    wall: dict


class _Chunks:
    """One compiled program per chunk length (every chunk but perhaps the last has the same
    length), compiled ahead of its first call with its seconds added to ``wall``."""

    def __init__(self, placement, make_chunk, algo_cfg, env, wall: dict):
        from rlbench.parallel import over_seeds

        self._jit = lambda n: placement.jit(
            over_seeds(make_chunk(algo_cfg, env, n)), num_shared=1, donate=True
        )
        self._compiled = {}
        self._wall = wall

    def __call__(self, state, start: int, n: int):
        """Run iterations ``start .. start + n`` -> (state, host metrics ``[seed, n]``, seconds)."""
        import jax

        from rlbench.parallel import to_host

        if n not in self._compiled:
            t0 = time.perf_counter()
            self._compiled[n] = self._jit(n).lower(state, 0).compile()
            self._wall["compile_seconds"] += time.perf_counter() - t0
        t0 = time.perf_counter()
        state, m = self._compiled[n](state, start)
        m = to_host(jax.block_until_ready(m))
        return state, m, time.perf_counter() - t0


@dataclasses.dataclass
class _Outputs:
    """The run directory's files. ``metrics.csv`` after every chunk; the checkpoint and
    ``policy.msgpack`` after the last chunk, on a stop request and every ``checkpoint_every``
    chunks. Only the main process writes files; every process takes part in a checkpoint."""

    run_dir: str
    main_process: bool
    checkpoint_every: int
    policy_of: object  # the algorithm's state -> acting parameters (policy.msgpack)

    def write(self, name: str, text: str) -> None:
        from rlbench import results

        if self.main_process:
            results.atomic_write(os.path.join(self.run_dir, name), text)

    def after_chunk(self, state, run: _RunRecord, chunks_done: int, final: bool):
        from rlbench import checkpoint, results
        from rlbench.parallel import to_host

        self.write("metrics.csv", results.metrics_csv(results.mask_diverged(run.metrics)))
        every = self.checkpoint_every
        if final or (every and chunks_done % every == 0):
            path = os.path.join(self.run_dir, "checkpoint")
            checkpoint.save(path, state, run.metrics, run.start, run.wall)
            policy = to_host(self.policy_of(state))  # collective: every process
            if self.main_process:
                results.write_policy(self.run_dir, policy)


def _train(
    state,
    run: _RunRecord,
    chunks: _Chunks,
    outputs: _Outputs,
    writer,
    flag,
    run_cfg,
    algo_cfg,
) -> None:
    """The chunk loop: run, record and write chunks until the last iteration or a stop request,
    updating ``run`` in place (the state is donated chunk to chunk and not returned)."""
    import numpy as np

    total = algo_cfg.num_iterations
    chunk = run_cfg.chunk_iterations or auto_chunk(total)
    compile_before = run.wall["compile_seconds"]
    chunks_done = 0
    while run.start < total and not flag.stop:
        n = min(chunk, total - run.start)
        state, m, spent = chunks(state, run.start, n)
        # wall-clock at the end of each iteration, spread evenly over the chunk
        m["wall_seconds"] = np.broadcast_to(
            run.wall["run_seconds"] + spent * np.arange(1, n + 1) / n, m["env_steps"].shape
        ).copy()
        run.wall["run_seconds"] += spent
        writer.add(m, run.start)
        run.metrics = {
            k: np.concatenate([run.metrics[k], v], 1) if k in run.metrics else v
            for k, v in m.items()
        }
        run.start += n
        chunks_done += 1
        if chunks_done == 1 and run.start < total:
            compile_s = run.wall["compile_seconds"] - compile_before
            print(first_chunk_message(compile_s, spent, n, total - run.start), file=sys.stderr)
        if outputs.main_process:
            _progress(run_cfg, algo_cfg, run.start, total, run.wall["run_seconds"])
        final = run.start >= total or flag.stop
        outputs.after_chunk(state, run, chunks_done, final)


@contextlib.contextmanager
def _stop_requests():
    """A ``_StopFlag`` installed for SIGINT and SIGTERM while the block runs, the old handlers
    restored afterwards."""
    flag = _StopFlag()
    old_int = signal.signal(signal.SIGINT, flag)
    old_term = signal.signal(signal.SIGTERM, flag)
    try:
        yield flag
    finally:
        signal.signal(signal.SIGINT, old_int)
        signal.signal(signal.SIGTERM, old_term)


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
