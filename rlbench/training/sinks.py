"""Where a chunk's results go: the console's progress line, metrics.csv, TensorBoard and, every
``checkpoint_every`` chunks, on a stop request and at the end, the checkpoint and
``policy.msgpack`` (small objects the driver hands each chunk to, in the spirit of Brax's
``progress_fn``)."""

from __future__ import annotations

import os

from rlbench.storage import checkpoint, layout, results


class Sinks:
    """Where a chunk's results go: the console, metrics.csv, TensorBoard and, every
    ``checkpoint_every`` chunks, on a stop request and at the end, the checkpoint and
    ``policy.msgpack``. Only the main process writes files; every process takes part in a
    checkpoint."""

    def __init__(self, run_dir, run_cfg, algo, main_process: bool, config_text: str, console):
        self.run_dir, self.run_cfg, self.algo = run_dir, run_cfg, algo
        self.main_process, self.config_text, self.console = main_process, config_text, console
        self.tb = TensorBoard(run_dir, run_cfg.trials if main_process else 0)

    def after_chunk(self, state, record, m: dict, n: int, spent: float, done, final):
        """After a chunk of n iterations (``record``: the driver's RunRecord, updated)."""
        from rlbench.core.parallel import to_host

        self.tb.add(m)
        if self.main_process:
            self.console.progress(record.start, n, spent)
            results.atomic_write(
                os.path.join(self.run_dir, layout.METRICS),
                results.metrics_csv(results.mask_diverged(record.metrics)),
            )
        every = self.run_cfg.checkpoint_every
        if final or (every and done % every == 0):
            ckpt = os.path.join(self.run_dir, layout.CHECKPOINT)
            checkpoint.save(
                ckpt, state, record.metrics, record.start, record.wall, self.config_text
            )
            policy = to_host(self.algo.policy_of(state))  # collective: every process
            if self.main_process:
                results.write_policy(self.run_dir, policy)

    def close(self):
        self.tb.close()


class TensorBoard:
    """One TensorBoard run per seed under tb/seed_<i>, x axis = environment steps. Events are
    written in the training process's own thread, a chunk at a time (tensorboardX's synchronous
    ``EventsWriter``, not its ``SummaryWriter``, whose background thread and exit hook would
    each report a full disk again, with a traceback, after the run has said so in one line)."""

    def __init__(self, run_dir: str, seeds: int):
        try:
            from tensorboardX.event_file_writer import EventsWriter
        except ImportError:  # optional at run time; results never depend on it
            self.writers = []
            return
        self.writers = []
        for i in range(seeds):
            d = os.path.join(run_dir, "tb", f"seed_{i}")
            os.makedirs(d, exist_ok=True)
            self.writers.append(EventsWriter(os.path.join(d, "events")))

    def add(self, m: dict):
        """One chunk's metrics {name: [seeds, iterations]}: a scalar per finite value, at its
        iteration's environment steps, written through."""
        if not self.writers:
            return
        import time

        import numpy as np
        from tensorboardX.proto.event_pb2 import Event
        from tensorboardX.summary import scalar

        now = time.time()
        for s, w in enumerate(self.writers):
            for i in range(np.asarray(m["env_steps"]).shape[1]):
                step = int(m["env_steps"][s, i])
                for k, v in m.items():
                    x = float(v[s, i])
                    if np.isfinite(x):
                        w.write_event(Event(wall_time=now, step=step, summary=scalar(k, x)))
            w.flush()

    def close(self):
        """Closes every seed's file, then raises the first failure (a full disk) if any: a file
        whose last flush failed is closed all the same, so nothing retries it at exit."""
        failed = None
        for w in self.writers:
            try:
                w.close()
            except OSError as e:
                failed = failed or e
        self.writers = []
        if failed is not None:
            raise failed
