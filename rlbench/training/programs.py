"""A run set up (``prepare``: its devices, algorithm and environment, its memory checked) and its
compiled programs: the initialisation of every trial and chunks of ``n`` iterations,
vmapped over the trials (``parallel.over_seeds``) and placed on the run's devices. The one place
this recipe lives: the driver trains with it, and the benchmarks time it
(``benchmarks/seeds.py``, ``scaling.py``, ``brax_compare.py``), so what they measure is what a
run compiles.
"""

from __future__ import annotations

import dataclasses
import time

from rlbench.config import ConfigError, algorithms


def _now(fn, on_wait=None):
    return fn()


def check_memory(run_cfg, algo, algo_cfg, env, num_devices: int) -> None:
    """Refuse, before anything is allocated, a run whose state and working arrays would not fit
    in 90% of one device's memory (host memory for CPUs), naming what to reduce."""
    from rlbench.core.parallel import device_memory_bytes

    have = device_memory_bytes()
    if have is None:
        return
    per_seed = algo.memory_bytes(algo_cfg, env)
    per_device = run_cfg.trials // num_devices
    if per_seed * per_device > 0.9 * have:
        sizes = ", ".join(f"algo.{k}" for k in algorithms()[run_cfg.algo].sizes)
        what = f"seeds={run_cfg.seeds}"
        if run_cfg.sweep.fields:
            what += f" x {run_cfg.sweep.size} swept values"
        raise ConfigError(
            f"{what} needs about {per_seed * per_device / 2**30:,.1f} GiB per "
            f"device ({per_seed / 2**20:,.1f} MiB per seed, {per_device} seeds on each of "
            f"{num_devices}) but a device has {have / 2**30:.1f} GiB; at most "
            f"{int(0.9 * have // per_seed)} seeds per device fit (or reduce {sizes})"
        )


def check_backend(algo_cfg) -> None:
    """Refuse a dot algorithm that the backend's compiler lacks (tensor-core algorithms on a
    CPU) before anything is traced."""
    import jax

    from rlbench.config.fields import CPU_UPDATE_PRECISIONS

    name = getattr(algo_cfg, "update_precision", "process")
    if jax.default_backend() == "cpu" and name not in CPU_UPDATE_PRECISIONS:
        raise ConfigError(
            f"algo.update_precision={name} needs a GPU (XLA's CPU backend has no tensor-core "
            f"dots); on a CPU use one of {list(CPU_UPDATE_PRECISIONS)}"
        )


@dataclasses.dataclass
class Prepared:
    """What a run needs besides its directory, built and checked before the directory is
    claimed: the devices its seeds go to, its algorithm module and environment."""

    placement: object
    algo: object
    env: object


def prepare(run_cfg, algo_cfg) -> Prepared:
    """Devices, algorithm and environment of a run, refused (ConfigError) where the seeds do not
    divide over the devices or would not fit in their memory."""
    from rlbench import envs
    from rlbench.core.parallel import SeedSharding

    try:
        placement = SeedSharding.create(run_cfg.devices, run_cfg.trials)
    except ValueError as e:
        raise ConfigError(str(e)) from None
    algo = algorithms()[run_cfg.algo].load()
    check_backend(algo_cfg)
    env = envs.from_config(run_cfg.env)
    check_memory(run_cfg, algo, algo_cfg, env, placement.num_devices)
    return Prepared(placement, algo, env)


class Programs:
    """The programs of one configuration: ``placement`` (``parallel.SeedSharding``), the
    algorithm module, its config, the environment and the run's config (its seeds and sweep).
    ``wait(fn, on_wait=...)`` runs each compile and each call (the driver's waits in a worker
    thread so that Ctrl-C is seen at once; the default calls it here)."""

    def __init__(self, placement, algo, algo_cfg, env, run_cfg, wait=_now):
        from rlbench.training import trials as sweep

        self.placement, self.algo, self.algo_cfg, self.env = placement, algo, algo_cfg, env
        self.wait = wait
        self.run_cfg = run_cfg
        self.inputs = sweep.trial_inputs(run_cfg)
        self.batched = len(self.inputs)
        self._swept = self.batched == 2
        # a swept run's values ride beside its state in every chunk (never donated)
        self._per_trial = (placement.put(self.inputs[1]),) if self._swept else ()
        self._chunks: dict = {}
        self._init = None

    @classmethod
    def of(cls, run_cfg, algo_cfg, wait=_now) -> Programs:
        """The programs of a composed configuration (``rlbench.config.hydra.build``), its devices
        and memory checked as a run's are (``prepare``)."""
        p = prepare(run_cfg, algo_cfg)
        return cls(p.placement, p.algo, algo_cfg, p.env, run_cfg, wait)

    def _init_fn(self):
        from rlbench.training import trials as sweep

        return sweep.init_over_trials(self.algo, self.algo_cfg, self.env, self.batched)

    def state_like(self):
        """The trials' state as shapes and dtypes (``sweep.state_like``)."""
        from rlbench.training import trials as sweep

        return sweep.state_like(self.algo, self.algo_cfg, self.env, self.run_cfg)

    def init(self):
        """Every trial's initial state, placed on the devices (compiled on the first call)."""
        placed = self.placement.put(self.inputs)
        if self._init is None:
            init = self.placement.jit(self._init_fn(), batched=self.batched)
            lowered = init.lower(*placed)
            self._init = self.wait(lowered.compile)
        return self.wait(lambda: self._init(*placed))

    def compile_chunk(self, n: int, state, on_wait=None) -> float:
        """Compile the chunk of ``n`` iterations for ``state`` (an array tree or its shapes),
        once; -> the seconds it took (0 when compiled before)."""
        if n in self._chunks:
            return 0.0
        from rlbench.core.parallel import over_seeds
        from rlbench.training import trials as sweep

        fn = over_seeds(
            sweep.chunk_fn(self.algo, self.algo_cfg, self.env, n, self._swept), self.batched
        )
        jitted = self.placement.jit(fn, num_shared=2, donate=True, batched=self.batched)
        t0 = time.perf_counter()
        # the start and the run's length are arguments: one program serves every run length
        lowered = jitted.lower(state, *self._per_trial, 0, self.algo_cfg.num_iterations)
        self._chunks[n] = self.wait(lowered.compile, on_wait=on_wait)
        return time.perf_counter() - t0

    def has_chunk(self, n: int) -> bool:
        return n in self._chunks

    def compiled_chunk(self, n: int):
        """The compiled chunk of ``n`` iterations (``compile_chunk`` first), called as
        ``(state, *per_trial, start, total_iterations)``."""
        return self._chunks[n]

    def run_chunk(self, state, start: int, n: int):
        """Iterations ``start .. start + n`` of every trial -> (state, metrics [trial, n]) on
        the devices, finished; ``state`` is donated."""
        import jax

        run, total = self._chunks[n], self.algo_cfg.num_iterations
        return self.wait(lambda: jax.block_until_ready(run(state, *self._per_trial, start, total)))
