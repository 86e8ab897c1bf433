"""Training: the iteration scan and deterministic episodes every algorithm shares (``loop``; its
names, the algorithm protocol's helpers, are this package's), the trials of a run (``trials``),
its compiled programs (``programs``), the chunk loop and its sinks (``driver``, ``sinks``), and
starting or resuming a run (``launch``)."""

from rlbench.training.loop import (
    all_finite,
    close_iteration,
    episode_stats,
    evaluate_state,
    make_chunk,
    make_train,
    run_episodes,
    scan_iterations,
    tree_bytes,
)

__all__ = [
    "all_finite",
    "close_iteration",
    "episode_stats",
    "evaluate_state",
    "make_chunk",
    "make_train",
    "run_episodes",
    "scan_iterations",
    "tree_bytes",
]
