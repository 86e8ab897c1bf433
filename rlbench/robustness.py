"""``python -m rlbench.robustness RUN_DIR... [--out DIR]`` (``rlbench-robustness``): the final
policies on perturbed bodies, one perturbation at a time. Writes ``<RUN>/robustness.json`` per run
(``rlbench.evaluation.robustness``), and with ``--out``: ``robustness.json`` (every run),
``robustness.md`` (a table per perturbation) and ``robustness_<env>.png``
(``rlbench.reporting.robustness``).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from rlbench.evaluation.robustness import (
    DEFAULT_NOISE,
    DEFAULT_SCALES,
    DEFINITIONS,
    EPISODE_SEED,
    evaluate_runs,
)
from rlbench.reporting.robustness import write
from rlbench.runtime import entry


def _floats(text: str, name: str) -> tuple:
    try:
        values = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise SystemExit(
            f"rlbench.robustness: {name} must be comma-separated numbers; got {text!r}"
        ) from None
    if not values or any(not np.isfinite(v) or v < 0 for v in values):
        raise SystemExit(f"rlbench.robustness: {name} must be finite numbers >= 0; got {text!r}")
    return values


def main(argv=None) -> None:
    p = argparse.ArgumentParser(
        description=f"{__doc__}\n{DEFINITIONS}", formatter_class=argparse.RawTextHelpFormatter
    )
    p.add_argument("runs", nargs="+", help="run directories (rlbench.run's layout)")
    p.add_argument("--out", default=None, help="folder for robustness.md/.png/.json of all runs")
    p.add_argument("--episodes", type=int, default=10, help="episodes per seed and setting")
    p.add_argument(
        "--seed", type=int, default=EPISODE_SEED, help="key of the episodes' initial states"
    )
    p.add_argument(
        "--scales",
        default=",".join(map(str, DEFAULT_SCALES)),
        help="factors for mass, friction, actuator_gain and gravity",
    )
    p.add_argument(
        "--noise",
        default=",".join(map(str, DEFAULT_NOISE)),
        help="observation noise standard deviations",
    )
    args = p.parse_args(argv)
    if args.episodes < 1:
        raise SystemExit(f"rlbench.robustness: --episodes must be >= 1; got {args.episodes}")
    scales, noise = _floats(args.scales, "--scales"), _floats(args.noise, "--noise")
    if any(s == 0 for s in scales):
        raise SystemExit(
            "rlbench.robustness: --scales must be > 0 (a body without mass or gravity "
            "reversed is not a perturbation)"
        )
    say = lambda t: print(f"[rlbench.robustness] {t}", file=sys.stderr, flush=True)
    entry.run(robustness, args, scales, noise, say, name="rlbench.robustness")


def robustness(args, scales, noise, say) -> None:
    records = evaluate_runs(args.runs, args.episodes, args.seed, scales, noise, say)
    if args.out:
        write(args.out, records, say)


if __name__ == "__main__":
    main()
