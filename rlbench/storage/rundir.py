"""Run directories: written by one process at a time, never reused by a new run, and created
only once a configuration has passed its checks.

``claim_new`` takes a fresh directory for a new run (a default name that is taken gets a suffix:
``_2``, ``_3``, ...; an explicitly named one that holds anything is refused). ``claim_existing``
takes a run's directory to resume it. Either holds an exclusive lock (``.lock``, flock) until
``release``; a second process on the same directory is refused, naming the one that holds it.
"""

from __future__ import annotations

import fcntl
import os
from dataclasses import dataclass

from rlbench.runtime.entry import UserError
from rlbench.storage import layout

LOCK = ".lock"


class RunDirError(UserError, ValueError):
    """A run directory that cannot be used as asked."""


@dataclass
class Claim:
    path: str
    fd: int
    created: bool  # this process made the directory (so it may remove it if nothing was written)

    def release(self, keep: bool = True) -> None:
        """Unlock; where nothing but the lock was written and this process made the directory,
        remove it too (a failed start leaves nothing behind)."""
        os.close(self.fd)
        if keep or not self.created:
            return
        try:
            if set(os.listdir(self.path)) <= {LOCK}:
                os.remove(os.path.join(self.path, LOCK))
                os.rmdir(self.path)
        except OSError:
            pass


def _lock(path: str, created: bool) -> Claim:
    fd = os.open(os.path.join(path, LOCK), os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "another process"
        os.close(fd)
        raise RunDirError(
            f"{path} is being written by {holder}; wait for it or use another directory"
        ) from None
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"process {os.getpid()}".encode(), 0)
    return Claim(path, fd, created)


def _make(path: str) -> bool:
    """Create ``path`` (and its parents); -> whether this call created it."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    try:
        os.mkdir(path)
        return True
    except FileExistsError:
        if not os.path.isdir(path):
            raise RunDirError(f"{path} exists and is not a directory") from None
        return False


def _holds_anything(path: str) -> bool:
    return bool(set(os.listdir(path)) - {LOCK})


def _refuse_taken(path: str) -> None:
    what = "a run" if os.path.exists(os.path.join(path, layout.CONFIG)) else "files"
    raise RunDirError(
        f"{path} already holds {what}; a new run needs a new directory"
        + (f" (continue that run with resume={path})" if what == "a run" else "")
    )


def claim_new(path: str, default_name: bool) -> Claim:
    """A fresh directory for a new run at ``path``; where ``default_name`` (the name was made from
    the date and time, not given), a taken name moves on to ``path_2``, ``path_3``, ...
    A directory that holds anything is never written to, not even a lock."""
    for n in range(1, 1000):
        candidate = path if n == 1 else f"{path}_{n}"
        if os.path.isdir(candidate) and _holds_anything(candidate):
            if default_name:
                continue
            _refuse_taken(candidate)
        created = _make(candidate)
        try:
            claim = _lock(candidate, created)
        except RunDirError:
            if default_name:
                continue
            raise
        if not _holds_anything(candidate):  # no other process filled it meanwhile
            return claim
        claim.release()
        if not default_name:
            _refuse_taken(candidate)
    raise RunDirError(f"{path}: no free name among {path}_2 .. {path}_999")


def claim_existing(path: str, marker: str = layout.CONFIG) -> Claim:
    """A run's (or a study's) own directory, to resume it; ``marker`` is the file that makes it
    one."""
    if not os.path.isfile(os.path.join(path, marker)):
        what = "study" if marker != layout.CONFIG else "run"
        raise RunDirError(f"resume={path}: not a {what} directory (no {marker})")
    return _lock(path, created=False)
