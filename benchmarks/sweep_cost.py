"""What a hyperparameter sweep costs beside a plain run: ``V`` values x ``S`` seeds in one program
(``sweep.algo.FIELD=[...]``) against the same configuration's ``S`` seeds, from the two runs'
own records (the drive plan ``benchmarks/plans/sweep_cost.toml`` trains both on one card, one
after the other).

  python benchmarks/sweep_cost.py PLAIN_RUN SWEPT_RUN --out benchmarks/results/sweep_cost_h100.json

The ratio is of training seconds (``run_seconds``: every chunk after its compile) and of whole
wall-clocks (compile included); both runs train the same iterations, so the training ratio is
the sweep's cost per environment step of all its trials against the plain run's.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from rlbench import results  # noqa: E402


def record(plain_dir: str, swept_dir: str, argv) -> dict:
    """The comparison of the two runs; RunFileError where either is not a finished run, and
    ValueError where they are not the same configuration with and without a sweep."""
    from rlbench.storage.provenance import environment_record

    plain, swept = results.read_summary(plain_dir), results.read_summary(swept_dir)
    if "sweep" not in swept or "sweep" in plain:
        raise ValueError("the first run must be plain and the second swept")
    same = ("algo", "env", "seeds", "iterations", "env_steps_per_seed")
    differ = [k for k in same if plain[k] != swept[k]]
    if differ:
        raise ValueError(f"the runs differ in {differ}: not one configuration with and without")
    per = lambda s: {k: s[k] for k in ("compile_seconds", "run_seconds", "env_steps_per_second")}
    values = swept["trials"] // swept["seeds"]
    return {
        **environment_record(argv),
        "plain_run": plain_dir,
        "swept_run": swept_dir,
        "plain_command": plain["command"],
        "swept_command": swept["command"],
        "runs_device": swept["device"]["device_kind"],
        "algo": plain["algo"],
        "env": plain["env"],
        "seeds": plain["seeds"],
        "values": values,
        "sweep": {k: v for k, v in swept["sweep"].items() if k == "algo"},
        "iterations": plain["iterations"],
        "env_steps_per_seed": plain["env_steps_per_seed"],
        "plain": per(plain),
        "swept": per(swept),
        "train_ratio": swept["run_seconds"] / plain["run_seconds"],
        "wall_ratio": (swept["run_seconds"] + swept["compile_seconds"])
        / (plain["run_seconds"] + plain["compile_seconds"]),
        "separate_runs_ratio": values,  # V separate plain runs cost V times one
        "per_value_final_return_mean": [
            (row["values"], row["final_return_mean"]) for row in swept["sweep"]["per_value"]
        ],
    }


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("plain")
    p.add_argument("swept")
    p.add_argument("--out", required=True)
    args = p.parse_args(argv)
    try:
        rec = record(args.plain, args.swept, sys.argv if argv is None else ["sweep_cost.py", *argv])
    except (results.RunFileError, ValueError) as e:
        raise SystemExit(f"sweep_cost.py: {e}") from None
    results.write_json(args.out, rec)
    print(json.dumps({k: rec[k] for k in ("runs_device", "values", "train_ratio", "wall_ratio")}))


if __name__ == "__main__":
    main()
