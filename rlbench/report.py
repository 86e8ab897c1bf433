"""``python -m rlbench.report RUN_DIR... [--out DIR]`` (``rlbench-report``): report.md and
report.html comparing saved runs, with their figures beside them (``rlbench.reporting``); the
gait labels play each seed's first evaluation episode (``rlbench.evaluation``).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

from rlbench.analysis import gaits
from rlbench.evaluation.gymnasium import first_episodes
from rlbench.reporting.report import write_report
from rlbench.runtime import entry
from rlbench.storage import results


def main(argv=None):
    p = argparse.ArgumentParser(description="Write report.md comparing saved runs.")
    p.add_argument("run_dirs", nargs="+")
    p.add_argument("--out", default="report", help="directory for report.md and its figures")
    p.add_argument("--no-gaits", action="store_true", help="skip the rollouts for gait labels")
    for f in dataclasses.fields(gaits.GaitThresholds):
        p.add_argument(
            f"--{f.name.replace('_', '-')}",
            type=type(f.default),
            default=f.default,
            help=f"gait threshold (default {f.default})",
        )
    p.add_argument("--study", default=None, help="a study's study.json: its section and timeline")
    args = p.parse_args(argv)
    th = gaits.GaitThresholds(
        **{f.name: getattr(args, f.name) for f in dataclasses.fields(gaits.GaitThresholds)}
    )
    from rlbench.runtime import cache
    from rlbench.runtime.noise import quiet
    from rlbench.runtime.processes import interruptible

    quiet()
    cache.enable()
    interruptible(entry.named("rlbench.report"), _report, args, th, name="rlbench.report")


def _report(args, th) -> None:
    say = lambda line: print(f"[rlbench.report] {line}", file=sys.stderr, flush=True)
    study = results.read_json(args.study) if args.study else None
    episodes_of = None if args.no_gaits else first_episodes
    print(write_report(args.run_dirs, args.out, episodes_of, th, say, study))


if __name__ == "__main__":
    main()
