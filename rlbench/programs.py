"""A run's compiled programs: the initialisation of every trial and chunks of ``n`` iterations,
vmapped over the trials (``parallel.over_seeds``) and placed on the run's devices. The one place
this recipe lives: the driver trains with it, and the benchmarks time it
(``benchmarks/seeds.py``, ``scaling.py``, ``brax_compare.py``), so what they measure is what a
run compiles.
"""

from __future__ import annotations

import time


def _now(fn, on_wait=None):
    return fn()


class Programs:
    """The programs of one configuration: ``placement`` (``parallel.SeedSharding``), the
    algorithm module, its config, the environment and the run's config (its seeds and sweep).
    ``wait(fn, on_wait=...)`` runs each compile and each call (the driver's waits in a worker
    thread so that Ctrl-C is seen at once; the default calls it here)."""

    def __init__(self, placement, algo, algo_cfg, env, run_cfg, wait=_now):
        from rlbench import sweep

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
        """The programs of a composed configuration (``cli.build``), its devices and memory
        checked as a run's are (``driver.prepare``)."""
        from rlbench.driver import prepare

        p = prepare(run_cfg, algo_cfg)
        return cls(p.placement, p.algo, algo_cfg, p.env, run_cfg, wait)

    def _init_fn(self):
        from rlbench import sweep

        return sweep.init_over_trials(self.algo, self.algo_cfg, self.env, self.batched)

    def state_like(self):
        """The trials' state as shapes and dtypes (``sweep.state_like``)."""
        from rlbench import sweep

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
        from rlbench import sweep
        from rlbench.parallel import over_seeds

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
