"""The start-up noise of dependencies that says nothing to a user, filtered in rlbench's own
entry points (``quiet``), never globally for other programs."""

from __future__ import annotations

import contextlib
import io
import logging
import os
import sys
import warnings


def quiet() -> None:
    """Silence what dependencies print at import and start-up that says nothing to a user: the
    MJX warp back-end's import failure (rlbench uses the JAX back-end), JAX's note about absent
    TPU libraries, MuJoCo's and Gymnasium's deprecation warnings (rlbench keeps v4 semantics on
    purpose), absl's INFO logging, and a late storage callback onto a closed event loop
    (``drop_closed_loop_callbacks``)."""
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
