"""Jobs: child processes that a study (``rlbench.study``) and the GPU driver
(``benchmarks/gpu/drive.py``) run side by side. A job is an argv, an environment overlay, the
file test that says it is done, and the jobs it waits for; only argv, environment, exit codes
and files cross the process boundary. Each job runs in its own process group, so that a job
stuck in a C call (a renderer, a compiler) is a process group to kill, and dies with its parent.

One thread does everything: start what is ready where a slot is free, forward each child's
output lines (prefixed with the job's label) to the console and to the job's log, mark the
moments the job's output names (``marks``), time out what runs too long, and stop on request:
SIGTERM to every job, then, after a grace period, SIGKILL.
"""

from __future__ import annotations

import dataclasses
import os
import re
import selectors
import shlex
import signal
import subprocess
import sys
import time
from collections.abc import Callable

from rlbench.runtime import processes

TAG = re.compile(r"^\[[\w.\- ]+\] ")  # a child's own "[rlbench] " prefix, replaced by the label


@dataclasses.dataclass
class Job:
    """One child process. ``done()``: whether its output is already there (a job done before it
    starts is not run: a resumed study recomputes nothing). ``after``: names of jobs that must
    end done first (if one fails or is skipped, this one is skipped). ``pool``: which slots it
    takes. ``env``: overlay on the parent's environment; ``env_at_start()`` adds to it when the
    job starts (what an earlier job decided). ``marks``: name -> pattern; the first output line
    matching each is timed (a training run's end of compiling). ``timeout``: seconds before
    SIGTERM (or the moment ``deadline``), then ``grace`` seconds before SIGKILL."""

    name: str
    argv: list[str]
    label: str = ""
    done: Callable[[], bool] = lambda: False
    after: tuple[str, ...] = ()
    pool: str = "device"
    env: dict = dataclasses.field(default_factory=dict)
    env_at_start: Callable[[], dict] | None = None
    log: str | None = None
    marks: dict = dataclasses.field(default_factory=dict)
    timeout: float | None = None
    deadline: float | None = None  # time.monotonic() at which it gets SIGTERM, whatever its timeout
    grace: float = 90.0
    skip_reason: Callable[[], str | None] | None = None  # a reason not to run, asked at start

    @property
    def command(self) -> str:
        return shlex.join(self.argv)


@dataclasses.dataclass
class Outcome:
    """How a job ended: ``status`` is done, done earlier, failed, timed out, stopped or skipped;
    times are seconds since the scheduler started."""

    status: str
    returncode: int | None = None
    queued: float = 0.0
    started: float | None = None
    ended: float | None = None
    marks: dict = dataclasses.field(default_factory=dict)
    reason: str = ""
    slot: dict = dataclasses.field(default_factory=dict)
    pid: int | None = None  # also its process group's id

    def to_json(self) -> dict:
        return {k: v for k, v in dataclasses.asdict(self).items() if v not in (None, "", {})}


class _Running:
    def __init__(self, job: Job, proc: subprocess.Popen, slot: dict, log):
        self.job, self.proc, self.slot, self.log = job, proc, slot, log
        self.buffer = b""
        self.term_at: float | None = None  # when SIGTERM was sent
        self.timed_out = False


class Scheduler:
    """Runs jobs in ``pools`` (name -> one environment overlay per slot: a slot per job at a
    time, e.g. ``{"CUDA_VISIBLE_DEVICES": "0"}``), in the order given as their inputs are ready.
    ``echo(line)`` prints the jobs' lines."""

    def __init__(self, pools: dict[str, list[dict]], echo=None, on_end=None, cwd=None):
        self.pools = {k: list(v) for k, v in pools.items()}
        self.free = {k: list(range(len(v))) for k, v in pools.items()}
        self.on_end = on_end  # on_end(job, outcome) as each job ends
        self.echo = echo or (lambda t: print(t, file=sys.stderr, flush=True))
        self.cwd = cwd
        self.t0 = time.monotonic()
        self.running: dict[str, _Running] = {}
        self.outcomes: dict[str, Outcome] = {}
        self.stopping: float | None = None  # grace seconds once a stop is asked for
        self.stop_at: float | None = None

    def now(self) -> float:
        return time.monotonic() - self.t0

    # -- stopping ------------------------------------------------------------------------------
    def stop(self, grace: float) -> None:
        """Ask every running job to stop (SIGTERM), start nothing more, and SIGKILL whatever
        still runs ``grace`` seconds later."""
        if self.stopping is None:
            self.stopping, self.stop_at = grace, time.monotonic() + grace
            for r in self.running.values():
                self._signal(r, signal.SIGTERM)

    def kill_all(self) -> None:
        for r in self.running.values():
            self._signal(r, signal.SIGKILL)

    @staticmethod
    def _signal(r: _Running, sig) -> None:
        if sig == signal.SIGTERM and r.term_at is None:
            r.term_at = time.monotonic()
        try:
            os.killpg(r.proc.pid, sig)
        except (ProcessLookupError, PermissionError):
            pass

    # -- running -------------------------------------------------------------------------------
    def run(self, jobs: list[Job]) -> dict[str, Outcome]:
        """Run ``jobs`` to the end (or to a stop); -> each job's outcome, by name."""
        names = [j.name for j in jobs]
        if len(set(names)) != len(names):
            raise ValueError("job names must be unique")
        for j in jobs:
            if j.pool not in self.pools:
                raise ValueError(f"job {j.name}: no pool {j.pool!r}")
        pending = list(jobs)
        queued = self.now()
        for j in jobs:
            self.outcomes[j.name] = Outcome("pending", queued=queued)
        selector = selectors.DefaultSelector()
        try:
            while pending or self.running:
                if self.stopping is None:
                    pending = self._start_ready(pending, selector)
                else:
                    for j in pending:
                        self._end(j, "stopped", reason="not started: the study was stopped")
                    pending = []
                    if time.monotonic() >= self.stop_at:
                        self.kill_all()
                self._read(selector, 0.2 if self.running else 0.0)
                self._reap(selector)
                self._time_out()
        finally:
            self.kill_all()
            selector.close()
        return self.outcomes

    def _start_ready(self, pending: list[Job], selector) -> list[Job]:
        """Start every pending job whose inputs are done, where its pool has a free slot, and
        settle those that need not run; -> the jobs still pending."""
        left = []
        for j in pending:
            states = [self.outcomes[a].status for a in j.after]
            if any(s in ("failed", "timed out", "stopped", "skipped") for s in states):
                bad = next(a for a in j.after if self.outcomes[a].status not in _DONE)
                self._end(j, "skipped", reason=f"{bad} did not finish")
            elif all(s in _DONE for s in states):
                if j.done():
                    self._end(j, "done earlier")
                elif j.skip_reason and (why := j.skip_reason()):
                    self._end(j, "skipped", reason=why)
                elif self.free[j.pool]:
                    self._launch(j, self.free[j.pool].pop(0), selector)
                else:
                    left.append(j)
            else:
                left.append(j)
        return left

    def _launch(self, j: Job, slot: int, selector) -> None:
        overlay = {**self.pools[j.pool][slot], **j.env}
        if j.env_at_start:
            overlay.update(j.env_at_start())
        env = {**os.environ, "PYTHONUNBUFFERED": "1", **{k: str(v) for k, v in overlay.items()}}
        log = None
        if j.log:
            os.makedirs(os.path.dirname(os.path.abspath(j.log)), exist_ok=True)
            log = open(j.log, "a")
            log.write(f"$ {j.command}\n")
            log.flush()
        proc = subprocess.Popen(
            j.argv,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            env=env,
            cwd=self.cwd,
            start_new_session=True,  # its own group: a signal or a kill reaches all of it
            preexec_fn=processes.die_with_parent,
        )
        os.set_blocking(proc.stdout.fileno(), False)
        r = _Running(j, proc, {"pool": j.pool, "slot": slot, **self.pools[j.pool][slot]}, log)
        self.running[j.name] = r
        selector.register(proc.stdout, selectors.EVENT_READ, r)
        o = self.outcomes[j.name]
        o.started, o.status, o.slot, o.pid = self.now(), "running", r.slot, proc.pid

    def _read(self, selector, timeout: float) -> None:
        if not self.running:
            return
        for key, _ in selector.select(timeout):
            r = key.data
            try:
                data = os.read(key.fd, 65536)
            except BlockingIOError:
                continue
            if not data:
                continue
            r.buffer += data
            *lines, r.buffer = r.buffer.split(b"\n")
            for raw in lines:
                self._line(r, raw.decode("utf-8", "replace").rstrip("\r"))

    def _line(self, r: _Running, text: str) -> None:
        if r.log:
            r.log.write(text + "\n")
            r.log.flush()
        o = self.outcomes[r.job.name]
        for mark, pattern in r.job.marks.items():
            if mark not in o.marks and re.search(pattern, text):
                o.marks[mark] = self.now()
        if text.strip():
            label = r.job.label or r.job.name
            self.echo(f"[{label}] {TAG.sub('', text)}")

    def _reap(self, selector) -> None:
        for name, r in list(self.running.items()):
            code = r.proc.poll()
            if code is None:
                continue
            rest = r.proc.stdout.read() or b""  # what the pipe still holds
            r.buffer += rest
            for raw in r.buffer.split(b"\n") if r.buffer else []:
                self._line(r, raw.decode("utf-8", "replace").rstrip("\r"))
            selector.unregister(r.proc.stdout)
            r.proc.stdout.close()
            if r.log:
                r.log.write(f"[exit {code}]\n")
                r.log.close()
            del self.running[name]
            self.free[r.job.pool].append(r.slot["slot"])
            self.free[r.job.pool].sort()
            if code == 0 and r.job.done():  # also where its budget's SIGTERM came in its last chunk
                status = "done"
            elif r.timed_out:
                status = "timed out"
            elif r.term_at is not None or self.stopping is not None:
                status = "stopped"
            else:
                status = "failed"
            self._end(r.job, status, code)

    def _time_out(self) -> None:
        t = time.monotonic()
        for r in self.running.values():
            o = self.outcomes[r.job.name]
            started = self.t0 + o.started
            late = r.job.timeout is not None and t - started > r.job.timeout
            if r.term_at is None and (late or (r.job.deadline is not None and t > r.job.deadline)):
                r.timed_out = True
                self._signal(r, signal.SIGTERM)
            if r.term_at is not None and t - r.term_at > r.job.grace:
                self._signal(r, signal.SIGKILL)

    def _end(self, j: Job, status: str, code: int | None = None, reason: str = "") -> None:
        o = self.outcomes[j.name]
        o.status, o.returncode, o.reason = status, code, reason
        if o.started is not None:
            o.ended = self.now()
        if self.on_end:
            self.on_end(j, o)


_DONE = ("done", "done earlier")
