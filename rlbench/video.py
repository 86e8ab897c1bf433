"""``python -m rlbench.video RUN_DIR`` (``rlbench-video``): one MP4 per seed of its final policy's
deterministic episode, and a mosaic of all with its middle frame as a still (``rlbench.reporting.
video``); ``--gymnasium-episodes`` films the episodes the run's Gymnasium check played.

  python -m rlbench.video --probe FILE   # can this host render and encode? (a study asks once)
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from rlbench.reporting.video import write_videos
from rlbench.runtime import entry


def probe_main(path: str) -> None:
    """``--probe FILE``: write what ``rendering.probe`` found to FILE (JSON); one line either
    way. Exit 0 once it is known, whatever it found."""
    from rlbench.runtime import rendering
    from rlbench.storage import results

    found = rendering.probe()
    results.write_json(path, found)
    if found["backend"]:
        print(f"[rlbench.video] MUJOCO_GL={found['backend']} renders; encoder {found['encoder']}")
    else:
        print(f"[rlbench.video] videos skipped: {found['reason']}", file=sys.stderr)


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["--probe"] and len(argv) == 2:
        return probe_main(argv[1])
    p = argparse.ArgumentParser(description="Render every seed's final policy of a run.")
    p.add_argument("run_dir")
    p.add_argument(
        "--gymnasium-episodes",
        action="store_true",
        help="render the episodes the run's Gymnasium check played (rlbench.evaluate "
        "--gymnasium writes them) instead of fresh MJX episodes",
    )
    p.add_argument(
        "--steps", type=int, default=None, help="episode steps to render (default: all, up to 1000)"
    )
    p.add_argument("--width", type=int, default=240, help="pixels per tile")
    p.add_argument("--height", type=int, default=180, help="pixels per tile")
    p.add_argument(
        "--max-fps",
        type=float,
        default=30.0,
        help="playback frame rate cap; steps are skipped so the video plays in real time",
    )
    args = p.parse_args(argv)
    if args.steps is not None and args.steps < 1:
        p.error(f"--steps must be at least 1, got {args.steps}")
    for name in ("width", "height"):
        if not 16 <= getattr(args, name) <= 4096:
            p.error(f"--{name} must be between 16 and 4096 pixels, got {getattr(args, name)}")
    if not (args.max_fps > 0 and np.isfinite(args.max_fps)):
        p.error(f"--max-fps must be a positive number, got {args.max_fps}")
    from rlbench.runtime import cache
    from rlbench.runtime.noise import quiet
    from rlbench.runtime.processes import interruptible

    quiet()
    cache.enable()
    interruptible(entry.named("rlbench.video"), _videos, args, name="rlbench.video")


def _videos(args) -> None:
    from rlbench.evaluation.gymnasium import read_episodes
    from rlbench.evaluation.loading import load_run

    say = lambda line: print(f"[rlbench.video] {line}", file=sys.stderr, flush=True)
    run = load_run(args.run_dir)
    episodes = read_episodes(args.run_dir) if args.gymnasium_episodes else None
    if episodes is None:
        say(f"rolling out {run.run_cfg.seeds} seeds ...")
    try:
        paths = write_videos(run, args.steps, args.width, args.height, args.max_fps, say, episodes)
    except (RuntimeError, ImportError, OSError, ValueError) as e:
        from rlbench.config.hydra import first_line

        print(f"rlbench.video: no video ({type(e).__name__}: {first_line(e)})", file=sys.stderr)
        sys.exit(1)
    for path in paths:
        print(path)


if __name__ == "__main__":
    main()
