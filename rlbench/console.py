"""What a user sees while rlbench works: one header, a notice while XLA compiles (with the elapsed
time), a progress line per chunk, one closing line; each also appended to the run's ``run.log``.
And the start-up noise of dependencies that does not concern a user, filtered in rlbench's own
entry points (``quiet``), never globally for other programs.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import io
import logging
import os
import signal
import sys
import time
import warnings

CACHE_ENV = "RLBENCH_COMPILATION_CACHE"  # a directory, or "off"


def quiet() -> None:
    """Silence what dependencies print at import and start-up that says nothing to a user: the
    MJX warp back-end's import failure (rlbench uses the JAX back-end), JAX's note about absent
    TPU libraries, MuJoCo's and Gymnasium's deprecation warnings (rlbench keeps v4 semantics on
    purpose), absl's INFO logging, and a late storage callback onto a closed event loop
    (``drop_closed_loop_callbacks``). Then turn on JAX's persistent compilation cache."""
    os.environ.setdefault("TF_CPP_MIN_LOG_LEVEL", "2")
    drop_closed_loop_callbacks()
    try:  # gymnasium puts its own warning filter first when imported: ours go in front of it
        import gymnasium  # noqa: F401
    except ImportError:
        pass
    for pattern in (".*settotalmass.*", ".*is out of date.*", ".*v4 .*deprecated.*", ".*tpu.*"):
        warnings.filterwarnings("ignore", message=pattern)
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    logging.getLogger("jax._src.xla_bridge").setLevel(logging.ERROR)
    logging.getLogger("absl").setLevel(logging.WARNING)
    with contextlib.redirect_stdout(io.StringIO()) as out:
        try:
            import mujoco.mjx  # noqa: F401 - prints "Failed to import warp" where warp is absent
        except ImportError:
            pass
    for line in out.getvalue().splitlines():
        if "warp" not in line:
            print(line)
    try:
        import mujoco

        # the model files use a compiler attribute MuJoCo 4 deprecates; nothing a user can change
        mujoco.set_mju_user_warning(
            lambda msg: None if "settotalmass" in msg else print(f"MuJoCo: {msg}", file=sys.stderr)
        )
    except (ImportError, AttributeError):
        pass
    enable_compilation_cache()


def is_closed_loop_callback(exc_type, exc, tb) -> bool:
    """Whether an exception is a native library's completion callback landing on an asyncio loop
    that is already closed: ``RuntimeError('Event loop is closed')`` raised in
    ``loop.call_soon_threadsafe`` called straight from native code (the traceback starts there).
    When a checkpoint save fails (a full disk), orbax closes its loop while tensorstore still has
    writes in flight; each that completes later prints this traceback after rlbench has already
    said what failed and kept the last complete checkpoint."""
    return (
        exc_type is RuntimeError
        and str(exc) == "Event loop is closed"
        and tb is not None
        and tb.tb_frame.f_code.co_name == "call_soon_threadsafe"
    )


def posted_to_closed_loop(exc_type, exc, tb) -> bool:
    """Whether an exception is ``RuntimeError('Event loop is closed')`` raised inside
    ``loop.call_soon_threadsafe``, wherever it was called from."""
    names = []
    while tb is not None:
        names.append(tb.tb_frame.f_code.co_name)
        tb = tb.tb_next
    return (
        exc_type is RuntimeError
        and str(exc) == "Event loop is closed"
        and "call_soon_threadsafe" in names[-3:]
    )


class _ClosedLoopRecords(logging.Filter):
    """Drops concurrent.futures' "exception calling callback" records of a late callback."""

    def filter(self, record):
        return not (record.exc_info and posted_to_closed_loop(*record.exc_info))


def drop_closed_loop_callbacks() -> None:
    """Keep the late callbacks of a failed save from printing, on every path they take: from
    native code to ``sys.excepthook`` (``is_closed_loop_callback``), from a worker thread to
    ``threading.excepthook``, from a future's done-callback to the ``concurrent.futures``
    logger, and as an unraisable exception; everything else goes where it went before."""
    import threading

    previous = sys.excepthook
    if getattr(previous, "_rlbench_closed_loop_filter", False):
        return

    def hook(exc_type, exc, tb):
        if not is_closed_loop_callback(exc_type, exc, tb):
            previous(exc_type, exc, tb)

    hook._rlbench_closed_loop_filter = True
    sys.excepthook = hook
    thread_hook = threading.excepthook

    def in_thread(args):
        if not posted_to_closed_loop(args.exc_type, args.exc_value, args.exc_traceback):
            thread_hook(args)

    threading.excepthook = in_thread
    unraisable = sys.unraisablehook

    def unraisable_hook(args):
        if not posted_to_closed_loop(args.exc_type, args.exc_value, args.exc_traceback):
            unraisable(args)

    sys.unraisablehook = unraisable_hook
    logging.getLogger("concurrent.futures").addFilter(_ClosedLoopRecords())


def cache_dir() -> str | None:
    """Where compiled programs are kept between runs: $RLBENCH_COMPILATION_CACHE, JAX's own
    $JAX_COMPILATION_CACHE_DIR, or ~/.cache/rlbench/xla; None where turned off."""
    chosen = os.environ.get(CACHE_ENV) or os.environ.get("JAX_COMPILATION_CACHE_DIR")
    if chosen == "off":
        return None
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return chosen or os.path.join(base, "rlbench", "xla")


def enable_compilation_cache() -> str | None:
    import jax

    path = cache_dir()
    if path is None:
        jax.config.update("jax_enable_compilation_cache", False)
        return None
    try:
        os.makedirs(path, exist_ok=True)
    except OSError:
        return None
    jax.config.update("jax_compilation_cache_dir", path)
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 1.0)
    return path


_cache_hits = [0]


def _count_cache_hits(event: str, **_):
    if event == "/jax/compilation_cache/cache_hits":
        _cache_hits[0] += 1


def _listen_for_cache_hits():
    import jax

    if not getattr(_listen_for_cache_hits, "done", False):
        jax.monitoring.register_event_listener(_count_cache_hits)
        _listen_for_cache_hits.done = True


class Console:
    """The run's console lines on stderr, each also appended to ``log_path`` (if given)."""

    def __init__(self, log_path: str | None = None, prefix: str = "[rlbench] ", enabled=True):
        self.log_path, self.prefix, self.enabled = log_path, prefix, enabled
        self.tty = sys.stderr.isatty()
        self._compile_start = None
        self._notice_due = False
        self._hits_before = 0
        self._last_wait_line = 0.0
        self.suffix = lambda: ""  # appended to progress lines (a study's time left)

    def _log(self, text: str) -> None:
        if self.log_path and self.enabled:
            with open(self.log_path, "a") as f:
                f.write(time.strftime("%Y-%m-%d %H:%M:%S ") + text + "\n")

    def line(self, text: str) -> None:
        if not self.enabled:
            return
        end = "\n" if not self.tty else "\x1b[K\n"
        print(("\r" if self.tty else "") + self.prefix + text, end=end, file=sys.stderr, flush=True)
        self._log(text)

    def header(self, run_cfg, algo_cfg, device: dict, run_dir: str) -> None:
        """The run's first line; also what ``progress`` needs to know about the run."""
        env = run_cfg.env
        self.seeds, self.steps_per_iteration = run_cfg.trials, algo_cfg.steps_per_iteration
        self.total_iterations = algo_cfg.num_iterations
        steps = algo_cfg.num_iterations * algo_cfg.steps_per_iteration
        sweep = run_cfg.sweep
        swept = " x ".join(
            f"{len(v)} values of algo.{f}" for f, v in zip(sweep.fields, sweep.values, strict=True)
        )
        trials = f"{swept} x {run_cfg.seeds} seeds ({run_cfg.trials} trials)" if swept else ""
        self.line(
            f"{run_cfg.algo} on {env.name} ({env.model} model): "
            f"{trials or f'{run_cfg.seeds} seeds'} x "
            f"{steps:,} env steps on {device['seed_devices']} x {device['device_kind']} "
            f"({device['platform']}); writing {run_dir}"
        )

    def compiling(self, elapsed: float | None = None) -> None:
        """The notice while XLA compiles; called at the start, then every second. The notice
        waits a second: a program loaded from the compilation cache is ready before that and
        gets only ``compiled``'s line."""
        if elapsed is None:
            _listen_for_cache_hits()
            self._compile_start, self._hits_before = time.perf_counter(), _cache_hits[0]
            self._notice_due = True
            return
        if self._notice_due:
            self._notice_due = False
            where = cache_dir()
            self.line(
                "compiling (a configuration's first run compiles for minutes; later "
                + (f"runs load it from the cache in {where})" if where else "runs compile again)")
            )
        if self.tty:
            print(
                f"\r{self.prefix}compiling... {elapsed:.0f} s", end="", file=sys.stderr, flush=True
            )
        elif elapsed - self._last_wait_line >= 30:
            self._last_wait_line = elapsed
            self.line(f"compiling... {elapsed:.0f} s")

    def compiled(self, seconds: float) -> None:
        hit = _cache_hits[0] > self._hits_before
        self._last_wait_line = 0.0
        self.line(
            f"{'loaded from the compilation cache' if hit else 'compiled'} in {seconds:.1f} s"
        )

    def progress(self, done: int, n: int, chunk_seconds: float) -> None:
        """After a chunk that ended at iteration ``done``: the bar, steps, rate and the time left
        at this process's own pace (a resumed run's recorded seconds include earlier processes',
        which are not this pace)."""
        total, spi = self.total_iterations, self.steps_per_iteration
        rate = n * spi * self.seeds / max(chunk_seconds, 1e-9)
        left = (total - done) * chunk_seconds / max(n, 1)
        bar = "#" * int(30 * done / total)
        self.line(
            f"[{bar:<30}] iter {done}/{total} | {done * spi:,} steps/seed | {rate:,.0f} env "
            f"steps/s | {left / 60:.1f} min left{self.suffix()}"
        )

    def finished(self, summary: dict, wall: dict) -> None:
        for row in summary.get("sweep", {}).get("per_value", []):
            values = ", ".join(f"{k}={v:g}" for k, v in row["values"].items())
            mean = row["final_return_mean"]
            self.line(
                f"{values}: "
                + (
                    "every seed diverged"
                    if mean is None
                    else f"final return {mean:.1f} ± {row['final_return_std']:.1f}"
                )
            )
        mean, std = summary["final_return_mean"], summary["final_return_std"]
        result = "every seed diverged" if mean is None else f"final return {mean:.1f} ± {std:.1f}"
        self.line(
            f"{result} over {summary.get('trials', summary['seeds'])} "
            f"{'trials' if 'trials' in summary else 'seeds'}; "
            f"{summary['env_steps_per_second']:,.0f} env steps/s; "
            f"compile {wall['compile_seconds']:.1f} s, run {wall['run_seconds']:.1f} s"
        )


def wait_for(fn, *args, on_wait=None, every: float = 1.0):
    """``fn(*args)`` in a worker thread, the main thread waiting in short, interruptible steps
    (signal handlers run between them, even while the worker is inside a long C call);
    ``on_wait(seconds)`` every ``every`` seconds."""
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        future, t0 = pool.submit(fn, *args), time.perf_counter()
        while True:
            try:
                return future.result(timeout=every)
            except concurrent.futures.TimeoutError:
                if on_wait is not None:
                    on_wait(time.perf_counter() - t0)


def interruptible(fn, *args, name: str = "rlbench"):
    """``fn(*args)`` for a command whose every output is written whole or not at all (an
    evaluation, a video, a report): Ctrl-C or SIGTERM ends the process at once with status 130,
    whatever the work is doing (a renderer or a compiler inside a C call included), and says
    that what was written is intact."""

    def stop(signum, frame):
        print(f"[{name}] interrupted; the files already written are intact", file=sys.stderr)
        sys.stderr.flush()
        os._exit(130)

    old = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        return wait_for(fn, *args, every=0.2)
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)
