"""Work that must stay stoppable: a call in a worker thread the main thread waits on in short,
interruptible steps (``wait_for``), a command that ends at once on Ctrl-C (``interruptible``),
children that die with their parent (``die_with_parent``), and a scheduler of children that a
first signal stops and a second aborts (``stop_on_signals``)."""

from __future__ import annotations

import concurrent.futures
import os
import signal
import sys
import time


def die_with_parent() -> None:
    """In a child (``preexec_fn``, a pool initialiser): SIGKILL when the parent dies, so that a
    killed study leaves nothing running (Linux; elsewhere nothing)."""
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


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


def stop_on_signals(scheduler, grace: float, say, resume_hint: str = ""):
    """SIGINT and SIGTERM for a process that runs ``scheduler`` (``rlbench.studies.jobs.
    Scheduler``: ``stop(grace)``, ``kill_all()``, ``stopping``): the first stops every job
    (SIGTERM, then SIGKILL after ``grace`` seconds) and says how to resume;
    a second kills every job and exits at once with status 130. -> a function that restores the
    old handlers."""

    def handler(signum, frame):
        if scheduler.stopping is not None:
            scheduler.kill_all()
            say("aborted; every job killed (the files already written are intact)")
            sys.stderr.flush()
            os._exit(130)
        say(
            f"stop requested: every job stops within {grace:.0f} s (again to abort at once)"
            + (f"; {resume_hint}" if resume_hint else "")
        )
        scheduler.stop(grace)

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}

    def restore():
        for s, h in old.items():
            signal.signal(s, h)

    return restore
