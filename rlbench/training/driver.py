"""The driver: trains every seed of one configuration in one compiled program, chunk after chunk,
and hands each chunk to its sinks (console, metrics.csv, TensorBoard, checkpoints), in the spirit
of Brax's ``progress_fn``. ``execute`` is what ``rlbench.run`` and ``rlbench.study`` call.

Compiling and running happen in a worker thread while the main thread waits, so that Ctrl-C or
SIGTERM is seen at once, even during a long compile: the first asks the run to stop after the
chunk in flight (everything written), a second aborts at once (the last checkpoint intact).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import signal
import sys
import time

from rlbench.config import config_dict
from rlbench.runtime.processes import wait_for
from rlbench.storage import checkpoint, layout, results
from rlbench.training.programs import Prepared, prepare
from rlbench.training.sinks import Sinks


@dataclasses.dataclass
class RunRecord:
    """Where a run stands: the metrics so far (``[seed, iteration]`` arrays), the next iteration,
    and its compile and run seconds (a resumed run's include the earlier processes')."""

    metrics: dict
    start: int
    wall: dict
    finished: bool = False  # the checkpoint is of a run that had finished (now being extended)


def auto_chunk(iterations: int, chunks: int = 20) -> int:
    """Iterations per compiled chunk where ``chunk_iterations=0``: the longest that divides
    ``iterations`` into ``chunks`` to ``4 * chunks`` equal chunks, so that every chunk is one
    compiled program (a shorter last chunk is a second program: ~55 s of compiling for study PPO
    on an H200) and a stop request waits no longer than with ``chunks`` chunks;
    ``ceil(iterations / chunks)`` where no divisor fits."""
    for count in range(chunks, 4 * chunks + 1):
        if iterations % count == 0:
            return iterations // count
    return max(1, math.ceil(iterations / chunks))


class StopFlag:
    """Ctrl-C or SIGTERM: finish the chunk in flight, write everything, then stop; a second one
    aborts at once (exit 130) without waiting for the compiler or the chunk."""

    def __init__(self, say):
        self.stop = False
        self._say = say

    def __call__(self, signum, frame):
        if self.stop:
            self._say("aborted; the files already written and the last checkpoint are intact")
            sys.stderr.flush()
            os._exit(130)
        self.stop = True
        self._say("stop requested: ending after the chunk in flight (again to abort at once)")


@contextlib.contextmanager
def stop_requests(say):
    """A ``StopFlag`` for SIGINT and SIGTERM while the block runs, the old handlers restored."""
    flag = StopFlag(say)
    old = {s: signal.signal(s, flag) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield flag
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)


class Chunks:
    """The run's chunk programs (``programs.Programs``: one per chunk length; every chunk but
    perhaps the last has the same length), each compiled ahead of its first call with its
    seconds added to ``wall`` and the console told."""

    def __init__(self, programs, wall: dict, console):
        self._programs = programs
        self._wall = wall
        self._console = console

    def compile(self, state, n: int):
        if not self._programs.has_chunk(n):
            self._console.compiling()
            spent = self._programs.compile_chunk(n, state, on_wait=self._console.compiling)
            self._wall["compile_seconds"] += spent
            self._console.compiled(spent)

    def __call__(self, state, start: int, n: int):
        """Run iterations ``start .. start + n`` -> (state, host metrics ``[seed, n]``, seconds)."""
        from rlbench.core.parallel import to_host

        self.compile(state, n)
        t0 = time.perf_counter()
        state, m = self._programs.run_chunk(state, start, n)
        return state, to_host(m), time.perf_counter() - t0


def execute(
    run_cfg,
    algo_cfg,
    run_dir: str,
    console,
    resume: bool = False,
    command: str = "",
    prepared: Prepared | None = None,
) -> dict:
    """Train every seed of one configuration into ``run_dir`` (claimed by the caller) and write
    its files; ``resume`` continues from its checkpoint where it has one. Ctrl-C or SIGTERM
    stops it after the chunk in flight (``stop_requests``). ``prepared``: from ``prepare`` (built
    here if not given). -> the summary ({} when stopped before its first chunk)."""
    prepared = prepared or prepare(run_cfg, algo_cfg)
    with stop_requests(console.line) as flag:
        return _execute(run_cfg, algo_cfg, run_dir, console, resume, command, flag, prepared)


def _execute(run_cfg, algo_cfg, run_dir, console, resume, command, flag, prepared) -> dict:
    from rlbench.core.parallel import is_main_process
    from rlbench.storage import provenance
    from rlbench.training import trials as sweep
    from rlbench.training.programs import Programs

    placement, algo, env = prepared.placement, prepared.algo, prepared.env
    main_process = is_main_process()
    device = {**provenance.device_summary(), "seed_devices": placement.num_devices}
    device["device_kind"] = placement.mesh.devices.flat[0].device_kind
    console.header(run_cfg, algo_cfg, device, run_dir)
    config_text = results.config_yaml(config_dict(run_cfg, algo_cfg))
    programs = Programs(placement, algo, algo_cfg, env, run_cfg, wait=wait_for)
    ckpt_dir = os.path.join(run_dir, layout.CHECKPOINT)
    record = RunRecord({}, 0, {"compile_seconds": 0.0, "run_seconds": 0.0})
    if resume and checkpoint.exists(ckpt_dir):
        like = programs.state_like()
        checkpoint.check(ckpt_dir, like, _without_total(config_text))
        state, record.metrics, record.start, record.wall = checkpoint.restore(ckpt_dir, like)
        record.finished = _finished_at(run_dir) == record.start
        state = placement.put(state)
        console.line(f"resumed at iteration {record.start}/{algo_cfg.num_iterations}")
    else:
        if resume:
            console.line("no checkpoint yet: starting from the beginning")
        if main_process and not resume:
            results.write_config(run_dir, config_text, command)
        state = programs.init()
    chunks = Chunks(programs, record.wall, console)
    sinks = Sinks(run_dir, run_cfg, algo, main_process, _without_total(config_text), console)
    try:
        train_chunks(state, record, chunks, sinks, flag, run_cfg, algo_cfg)
    finally:
        sinks.close()
    if not record.metrics:
        console.line(f"stopped before the first chunk; resume={run_dir} starts it")
        return {}
    summary = {
        "algo": run_cfg.algo,
        "env": run_cfg.env.name,
        "env_model": run_cfg.env.model,
        "seeds": run_cfg.seeds,
        **results.summarize(
            record.metrics,
            record.start,
            algo_cfg.num_iterations,
            algo_cfg.steps_per_iteration,
            record.wall,
        ),
        "device": device,
        "versions": provenance.versions(),
        "git_revision": provenance.git_revision(),
        "date": provenance.now(),
        **results.commands(run_dir, command, resume),
    }
    summary.update(sweep.summary(run_cfg, summary["final_return_per_seed"]))
    if main_process:
        results.write_json(os.path.join(run_dir, layout.SUMMARY), summary)
    console.finished(
        summary, record.wall, results.no_return(summary), results.no_return_per_value(summary)
    )
    return summary


def _finished_at(run_dir: str) -> int | None:
    """The iterations a run had finished with (its complete summary's), else None."""
    path = os.path.join(run_dir, layout.SUMMARY)
    if not os.path.exists(path):
        return None
    s = results.read_summary(run_dir)
    return s.get("iterations") if s.get("complete") else None


def _without_total(config_text: str) -> str:
    """The config a checkpoint must match: raising total_steps (extending a run) is allowed."""
    return "\n".join(ln for ln in config_text.splitlines() if not ln.startswith("  total_steps:"))


def extended_from(record: RunRecord, total: int) -> int:
    """The iterations the run's automatic chunk length is chosen for: a finished run that is
    extended (``resume=RUN total_steps=N``) keeps the chunks of its first length, so that it runs
    the program it compiled then; any other run its own total."""
    done = record.start
    if record.finished and 0 < done < total and auto_chunk(done) <= total - done:
        return done
    return total


def train_chunks(state, record: RunRecord, chunks: Chunks, sinks, flag, run_cfg, algo_cfg) -> None:
    """The chunk loop: run, record and write chunks until the last iteration or a stop request,
    updating ``record`` in place (the state is donated chunk to chunk and not returned)."""
    import numpy as np

    total = algo_cfg.num_iterations
    chunk = run_cfg.chunk_iterations or auto_chunk(extended_from(record, total))
    chunks_done = 0
    while record.start < total and not flag.stop:
        n = min(chunk, total - record.start)
        chunks.compile(state, n)
        if flag.stop:
            break
        state, m, spent = chunks(state, record.start, n)
        # wall-clock at the end of each iteration, spread evenly over the chunk
        m["wall_seconds"] = np.broadcast_to(
            record.wall["run_seconds"] + spent * np.arange(1, n + 1) / n, m["env_steps"].shape
        ).copy()
        record.wall["run_seconds"] += spent
        record.metrics = {
            k: np.concatenate([record.metrics[k], v], 1) if k in record.metrics else v
            for k, v in m.items()
        }
        record.start += n
        chunks_done += 1
        final = record.start >= total or flag.stop
        sinks.after_chunk(state, record, m, n, spent, chunks_done, final)
