"""An independent check of ``rlbench.robustness``: the same final policies on the same perturbed
bodies, played in Gymnasium's own v4 environment on CPU MuJoCo, the perturbation applied to its
``mjModel`` as rlbench applies it to the MJX model (mass and inertia, sliding friction, actuator
gain or gravity times the factor; observation noise on what the policy sees).

  python benchmarks/robustness_gymnasium.py RUN_DIR --settings mass=0.75,friction=1.25 \\
      --episodes 3 --out benchmarks/results/robustness_gymnasium_cpu.json

Gymnasium steps the model's own constraint solver where a GPU run capped it, so its nominal
returns are the Gymnasium check's, not the MJX evaluation's; what the record shows is whether
each perturbation moves the returns the same way and as far.
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from rlbench import results  # noqa: E402
from rlbench.evaluation.robustness import KINDS, NOMINAL, RESULT_FILE  # noqa: E402


def perturb_mj(model, kind: str, value: float) -> None:
    """Apply one perturbation to a MuJoCo ``mjModel`` in place (obs_noise changes no model)."""
    if kind == "mass":
        model.body_mass[:] *= value
        model.body_inertia[:] *= value
    elif kind == "friction":
        model.geom_friction[:, 0] *= value
    elif kind == "actuator_gain":
        model.actuator_gainprm[:, 0] *= value
    elif kind == "gravity":
        model.opt.gravity[:] *= value


def play(run, s: int, kind: str, value: float, episodes: int, seed: int) -> list[float]:
    """Seed ``s``'s policy for ``episodes`` Gymnasium episodes on the perturbed body (the
    Gymnasium check's own episodes, ``rlbench.evaluation.gymnasium.play_seed``)."""
    from rlbench.evaluation.gymnasium import play_seed

    rng = np.random.default_rng(seed + s)
    noise = value if kind == "obs_noise" else 0.0
    returns, _, _ = play_seed(
        run,
        s,
        episodes,
        seed,
        perturb=lambda model: perturb_mj(model, kind, value),
        observe=lambda obs: obs + noise * rng.standard_normal(obs.shape),
    )
    return returns.tolist()


def main(argv=None) -> None:
    from rlbench.evaluation.loading import load_run
    from rlbench.storage.provenance import environment_record

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("run")
    p.add_argument(
        "--settings", required=True, help="kind=value,... (kinds: " + ", ".join(KINDS) + ")"
    )
    p.add_argument("--episodes", type=int, default=3)
    p.add_argument("--seed", type=int, default=12345)
    p.add_argument("--out", required=True)
    args = p.parse_args(argv)
    settings = []
    for item in args.settings.split(","):
        kind, _, value = item.partition("=")
        if kind not in KINDS:
            raise SystemExit(f"robustness_gymnasium.py: --settings: {kind!r} is not one of {KINDS}")
        settings.append((kind, float(value)))
    run = load_run(args.run)
    mjx_rec = results.read_json(os.path.join(args.run, RESULT_FILE))
    rows = []
    for kind, value in [("mass", NOMINAL["mass"]), *settings]:
        per_seed = [
            float(np.mean(play(run, s, kind, value, args.episodes, args.seed)))
            for s in range(run.run_cfg.trials)
        ]
        mjx = {r["value"]: r["mean"] for r in mjx_rec["curves"][kind]}.get(value)
        rows.append(
            {
                "kind": kind if value != NOMINAL[kind] else "nominal",
                "value": value,
                "gymnasium_mean": float(np.mean(per_seed)),
                "gymnasium_per_seed": per_seed,
                "mjx_mean": mjx,
            }
        )
        print(
            f"{rows[-1]['kind']} {value:g}: Gymnasium {rows[-1]['gymnasium_mean']:,.0f}, MJX {mjx:,.0f}"
        )
    header = environment_record(sys.argv if argv is None else ["robustness_gymnasium.py", *argv])
    record = {**header, "run": args.run, "episodes": args.episodes, "rows": rows}
    existing = results.read_json(args.out).get("runs", []) if os.path.exists(args.out) else []
    existing = [r for r in existing if r["run"] != args.run]
    # the file's header is its last command's; each run's entry keeps its own
    results.write_json(args.out, {**header, "runs": [*existing, record]})


if __name__ == "__main__":
    main()
