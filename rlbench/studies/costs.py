"""What a study's run will cost before it starts (``predict``), and the table of earlier runs the
study learns it from (``record``, ``load``, ``save``).

A run of a configuration measured before on the same kind of device (the same fingerprint: its
algorithm, body, every option that sets a shape or a loop length, its trials) is predicted from
that measurement: its compile seconds, and its seconds per iteration times this run's iterations
(a longer or a resumed run of the same shapes costs in proportion). Any other run is predicted by
the structural model: compile seconds from the table's runs of the same algorithm, else a default,
and training as its sequential calls times their latency, a training iteration being
``updates_per_iteration`` gradient updates after ``env_steps_per_iteration`` vectorised
environment steps, and each of the run's ``evaluations`` a time limit's worth of vectorised
steps (its episodes stepped together: on a GPU a latency-bound run's evaluations are a cost of
their own, about 13 s each for Hopper's 1,000 steps on an H200); both latencies are fitted to
the table's runs on the device where it has some, else the defaults below. A study writes the
table where later studies find it (``$RLBENCH_COST_TABLE``, else ``~/.cache/rlbench/costs.json``)
and a copy beside itself.
"""

from __future__ import annotations

import dataclasses
import json
import os

from rlbench.config.records import OffPolicySchedule

# seconds per sequential call where the table knows nothing of a device: a gradient update, a
# vectorised environment step; compile seconds per run. GPU values are the H100's: the study
# SAC's update (sac_speed_h100.json, 267 us), Hopper's step with the capped solver (9.9 ms for
# one environment, 18.7 ms for 1,024: physics_h100_solver_4x8.json; 16.7 ms for the study SAC's
# 64 on an H200: physics_h200_hopper_64.json) and the 10-seed study's compiles (paper_10_h100).
# Together they predict the study SAC's 5-seed Hopper run alone on an H100 (sac_speed_h100.json,
# 600 s of training) to 1% (tests/test_costs.py).
DEFAULTS = {
    "gpu": {"update": 2.7e-4, "env_step": 1.5e-2, "compile": 120.0},
    "cpu": {"update": 2e-3, "env_step": 3e-3, "compile": 40.0},
}
# options that set no shape and no loop length: runs differing only in them cost the same
UNSHAPED = ("total_steps", "learning_rate", "alpha_learning_rate", "gamma", "tau", "gae_lambda")
UNSHAPED += ("clip_eps", "vf_coef", "ent_coef", "init_alpha", "target_entropy", "reward_scale")
UNSHAPED += ("init_std",)


@dataclasses.dataclass
class Cost:
    """A run's predicted seconds: compiling, training, and which rule predicted them."""

    compile_s: float
    train_s: float
    source: str  # "measured" (its fingerprint's earlier run) or "model"

    @property
    def total_s(self) -> float:
        return self.compile_s + self.train_s

    def to_json(self) -> dict:
        return {**dataclasses.asdict(self), "total_s": self.total_s}


def updates_per_iteration(cfg) -> int:
    """Sequential gradient updates of one logged iteration: a replay learner's updates after
    each vectorised step, or PPO's epochs of minibatches."""
    if isinstance(cfg, OffPolicySchedule):
        return cfg.env_steps_per_iter_per_env * cfg.updates_per_step
    return getattr(cfg, "num_epochs", 1) * getattr(cfg, "num_minibatches", 1)


def env_steps_per_iteration(cfg) -> int:
    """Sequential vectorised environment steps of one logged iteration."""
    if isinstance(cfg, OffPolicySchedule):
        return cfg.env_steps_per_iter_per_env
    return getattr(cfg, "rollout_steps", 1)


def evaluations(cfg, iterations: int | None = None) -> int:
    """Deterministic evaluations a run makes in its first ``iterations`` (all of them by
    default): every ``eval_every``-th iteration and the run's last (``training.loop.
    scan_iterations``); an algorithm without the option evaluates its last only."""
    total = cfg.num_iterations
    n = total if iterations is None else iterations
    every = getattr(cfg, "eval_every", None)
    if not every:
        return int(n == total)
    return n // every + int(n == total and total % every != 0)


def _shape(run_cfg, cfg, iterations: int) -> dict:
    """What the structural model needs of a run of ``iterations`` iterations (a table row's
    fields): its calls per iteration and its evaluations with their steps."""
    return {
        "iterations": iterations,
        "updates_per_iteration": updates_per_iteration(cfg),
        "env_steps_per_iteration": env_steps_per_iteration(cfg),
        "evaluations": evaluations(cfg, iterations),
        "eval_steps": run_cfg.env.episode_length,
    }


def _sequential(row: dict) -> tuple[int, int]:
    """(updates, vectorised environment steps) a run makes in sequence, from its ``_shape``
    (a table row made before evaluations were recorded counts none)."""
    n = row["iterations"]
    steps = n * row["env_steps_per_iteration"] + row.get("evaluations", 0) * row.get(
        "eval_steps", 0
    )
    return n * row["updates_per_iteration"], steps


def fingerprint(run_cfg, algo_cfg, device: str) -> str:
    """What a run's cost depends on: the device, the algorithm, the body and its solver, the
    trials, and every option that sets a shape or a loop length."""
    shaped = {k: v for k, v in dataclasses.asdict(algo_cfg).items() if k not in UNSHAPED}
    env = dataclasses.asdict(run_cfg.env)
    key = [device, run_cfg.algo, env, run_cfg.trials, shaped]
    return json.dumps(key, sort_keys=True, default=str)


def _kind(device: str) -> str:
    return "cpu" if device.lower() == "cpu" else "gpu"


def fit(table: dict, device: str) -> dict:
    """The latencies and compile seconds of ``device``: least squares of training seconds on the
    (updates, vectorised environment steps) made in sequence over the table's runs there (the
    defaults where it has fewer than two distinct ones)."""
    import numpy as np

    rows = [r for r in table.get("runs", {}).values() if r["device"] == device]
    out = dict(DEFAULTS[_kind(device)])
    if rows:
        out["compile"] = float(np.median([r["compile_s"] for r in rows]))
    design = np.array([_sequential(r) for r in rows])
    if len(rows) >= 2 and np.linalg.matrix_rank(design) == 2:
        y = np.array([r["run_s"] for r in rows])
        (update, env_step), *_ = np.linalg.lstsq(design, y, rcond=None)
        if update > 0 and env_step > 0:
            out.update(update=float(update), env_step=float(env_step))
    return out


def predict(run_cfg, algo_cfg, device: str, table: dict) -> Cost:
    """A run's cost before it starts (the module's docstring says how)."""
    known = table.get("runs", {}).get(fingerprint(run_cfg, algo_cfg, device))
    iterations = algo_cfg.num_iterations
    if known:
        per_iteration = known["run_s"] / known["iterations"]
        return Cost(known["compile_s"], per_iteration * iterations, "measured")
    p = fit(table, device)
    updates, steps = _sequential(_shape(run_cfg, algo_cfg, iterations))
    return Cost(p["compile"], updates * p["update"] + steps * p["env_step"], "model")


def record(table: dict, run_cfg, algo_cfg, device: str, summary: dict) -> None:
    """A finished run's measurement into ``table`` (in place), under its fingerprint."""
    if not summary.get("iterations"):
        return
    table.setdefault("runs", {})[fingerprint(run_cfg, algo_cfg, device)] = {
        "device": device,
        "algo": run_cfg.algo,
        "env": run_cfg.env.name,
        **_shape(run_cfg, algo_cfg, summary["iterations"]),
        "compile_s": summary["compile_seconds"],
        "run_s": summary["run_seconds"],
    }


def table_path() -> str:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.environ.get("RLBENCH_COST_TABLE") or os.path.join(base, "rlbench", "costs.json")


def load(path: str | None = None) -> dict:
    """The table at ``path`` (``table_path()`` by default); empty where there is none or it
    cannot be read (a prediction then comes from the model)."""
    try:
        with open(path or table_path()) as f:
            table = json.load(f)
        return table if isinstance(table, dict) else {}
    except (OSError, ValueError):
        return {}


def save(table: dict, path: str | None = None) -> None:
    """The table written whole at ``path``; a table that cannot be written is skipped (it only
    improves predictions)."""
    from rlbench.storage import results

    path = path or table_path()
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        results.write_json(path, table)
    except OSError:
        pass
