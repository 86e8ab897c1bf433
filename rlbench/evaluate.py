"""``python -m rlbench.evaluate RUN_DIR [--gymnasium]`` (``rlbench-eval``): each seed's final
policy scored in MJX and, with --gymnasium, in Gymnasium's own v4 environment on CPU MuJoCo,
side by side (``rlbench.evaluation``).

  python -m rlbench.evaluate RUN_DIR                # MJX returns of each seed's final policy
  python -m rlbench.evaluate RUN_DIR --gymnasium    # ... and Gymnasium's (10 episodes a seed)
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

from rlbench.evaluation.gymnasium import gap_text, gymnasium_check
from rlbench.evaluation.loading import load_run
from rlbench.evaluation.rollouts import EPISODE_SEED, mjx_returns
from rlbench.runtime import entry
from rlbench.storage import layout


def main(argv=None):
    from rlbench.runtime import cache
    from rlbench.runtime.noise import quiet

    p = argparse.ArgumentParser(description="Score each seed's final policy of a run.")
    p.add_argument("run_dir")
    p.add_argument(
        "--seed", type=int, default=EPISODE_SEED, help="key for the fresh initial states"
    )
    p.add_argument("--episodes", type=int, default=10, help="episodes per seed")
    p.add_argument(
        "--gymnasium",
        action="store_true",
        help="also run each policy in Gymnasium's own v4 environment on CPU MuJoCo",
    )
    p.add_argument(
        "--mjx-from-summary",
        action="store_true",
        help="with --gymnasium: compare with each seed's final evaluation in training "
        "(summary.json) instead of fresh MJX episodes",
    )
    p.add_argument("--workers", type=int, default=1, help="processes playing the seeds")
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error(f"--episodes must be >= 1, got {args.episodes}")
    if args.workers < 1:
        p.error(f"--workers must be >= 1, got {args.workers}")
    from rlbench.runtime.processes import interruptible

    quiet()
    cache.enable()
    return interruptible(
        entry.named("rlbench.evaluate"), _evaluate, p, args, name="rlbench.evaluate"
    )


def _evaluate(p, args):
    from rlbench.storage import results

    cfg = results.read_config(args.run_dir)
    from rlbench.envs import GYMNASIUM_IDS

    name = (cfg.get("env") or {}).get("name")
    if args.gymnasium and name not in GYMNASIUM_IDS:
        p.error(
            f"--gymnasium: env.name={name!r} has no Gymnasium counterpart; it needs one "
            f"of {list(GYMNASIUM_IDS)}"
        )
    run = load_run(args.run_dir)
    say = lambda line: print(f"[rlbench.evaluate] {line}", file=sys.stderr, flush=True)
    if not args.gymnasium:
        mjx = mjx_returns(run, args.episodes, args.seed)
        for s, row in enumerate(mjx):
            print(f"seed {s}: MJX return {row.mean():.1f} ± {row.std():.1f} ({args.episodes} ep)")
        print(f"mean {mjx.mean(1).mean():.1f} ± {mjx.mean(1).std():.1f}")
        return {"mjx_returns": mjx.tolist()}
    mjx = None
    if args.mjx_from_summary:
        summary = results.read_summary(args.run_dir)
        missing = results.no_return(summary)
        if missing:
            print(f"rlbench.evaluate: {args.run_dir}: {missing}; nothing to check")
            sys.exit(3)
        mjx = np.asarray(summary["final_return_per_seed"], float)[:, None]
    report, _ = gymnasium_check(run, args.episodes, args.seed, say, mjx, args.workers)
    print("| seed | MJX | Gymnasium | gap | within tolerance |")
    print("|---|---|---|---|---|")
    for s in range(len(report["mjx_mean_per_seed"])):
        print(
            f"| {s} | {report['mjx_mean_per_seed'][s]:.1f} | "
            f"{report['gymnasium_mean_per_seed'][s]:.1f} ± {report['gymnasium_std_per_seed'][s]:.1f}"
            f" | {gap_text(report, s)} | "
            f"{'yes' if report['within_tolerance_per_seed'][s] else 'NO'} |"
        )
    print(
        f"| all | {report['mjx_mean']:.1f} ± {report['mjx_std']:.1f} | "
        f"{report['gymnasium_mean']:.1f} ± {report['gymnasium_std']:.1f} | | |"
    )
    print(f"written: {os.path.join(args.run_dir, layout.GYMNASIUM_EVAL)}")
    return report


if __name__ == "__main__":
    main()
