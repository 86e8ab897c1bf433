"""The one wrapper every entry point (``python -m rlbench.X``) runs its work through, so that
errors and exit codes are the same everywhere: what a user can act on is one line naming the
field, file or directory and exit 2 (1 for a failed write: a full disk), an interrupt says what
is intact and exits 130, and anything else is a bug and keeps its traceback."""

from __future__ import annotations

import errno
import sys
import typing


class UserError(Exception):
    """An error a user can act on, said in one line: a configuration refused, a file missing or
    damaged, a directory taken. ``prefix`` heads the line (a configuration's "invalid
    configuration: ")."""

    prefix = ""


def fail(message: str, code: int = 2, name: str = "rlbench") -> typing.NoReturn:
    """``name: message`` on stderr, and exit ``code``."""
    print(f"{name}: {message}", file=sys.stderr)
    sys.exit(code)


def describe(e: BaseException) -> str | None:
    """One line for an error a user can act on (None for anything else: a bug, shown whole)."""
    if isinstance(e, OSError) and e.errno == errno.ENOSPC:
        name = f" writing {e.filename}" if getattr(e, "filename", None) else ""
        return f"disk full{name}; files already written and the last complete checkpoint are intact"
    if isinstance(e, UserError):
        return f"{e.prefix}{e}"
    return None


def named(name: str):
    """``run`` for the entry point ``name`` (its lines read ``name: ...``)."""
    return lambda body, *args: run(body, *args, name=name)


def run(body, *args, name: str = "rlbench", interrupted: str = "interrupted"):
    """``body(*args)`` with the errors above turned into their line and exit code; Ctrl-C: the
    line ``interrupted`` and exit 130."""
    try:
        return body(*args)
    except KeyboardInterrupt:
        fail(interrupted, 130, name)
    except Exception as e:
        message = describe(e)
        if message is None:
            raise
        fail(message, 1 if isinstance(e, OSError) else 2, name)
