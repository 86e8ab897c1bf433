"""What a user sees while rlbench works: one header, a notice while XLA compiles (with the elapsed
time), a progress line per chunk, one closing line; each also appended to the run's ``run.log``.
"""

from __future__ import annotations

import sys
import time

from rlbench.runtime import cache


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
            cache.listen()
            self._compile_start, self._hits_before = time.perf_counter(), cache.hits[0]
            self._notice_due = True
            return
        if self._notice_due:
            self._notice_due = False
            where = cache.cache_dir()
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
        hit = cache.hits[0] > self._hits_before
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

    def finished(
        self, summary: dict, wall: dict, missing: str | None, missing_per_value: list
    ) -> None:
        """The run's last line, after a line per swept value; ``missing`` and
        ``missing_per_value``: why the run, and each value, has no final return
        (``results.no_return`` and ``results.no_return_per_value``)."""
        rows = summary.get("sweep", {}).get("per_value", [])
        for row, why in zip(rows, missing_per_value, strict=True):
            values = ", ".join(f"{k}={v:g}" for k, v in row["values"].items())
            mean, std = row["final_return_mean"], row["final_return_std"]
            self.line(
                f"{values}: " + (why if mean is None else f"final return {mean:.1f} ± {std:.1f}")
            )
        mean, std = summary["final_return_mean"], summary["final_return_std"]
        result = missing if mean is None else f"final return {mean:.1f} ± {std:.1f}"
        self.line(
            f"{result} over {summary.get('trials', summary['seeds'])} "
            f"{'trials' if 'trials' in summary else 'seeds'}; "
            f"{summary['env_steps_per_second']:,.0f} env steps/s; "
            f"compile {wall['compile_seconds']:.1f} s, run {wall['run_seconds']:.1f} s"
        )
