"""Hyperparameter values as a batch axis beside the seeds: the trials of a swept run.

``sweep.algo.learning_rate=[1e-4,3e-4,1e-3] seeds=5`` makes 15 trials, value-major: trial
``v * seeds + s`` is seed ``s`` (the key seed ``s`` of a plain run gets, so every value sees the
same random streams) under the v-th combination of swept values (``Sweep.combinations``). The
values travel beside each trial's state as float32 scalars, batched like it, and replace the
config's fields inside the traced program, so that every (value, seed) is one program; only the
fields a config declares ``SWEEPABLE`` (no array shape and no branch depends on them) may be
swept. Everything here is per trial; ``rlbench.core.parallel.over_seeds`` stays the one vmap.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from rlbench.core.parallel import seed_keys


def trial_keys(run_cfg) -> jax.Array:
    """[trials, 2] uint32: seed s's key for every combination of swept values, value-major."""
    return jnp.tile(seed_keys(run_cfg.seed, run_cfg.seeds), (run_cfg.sweep.size, 1))


def trial_values(run_cfg) -> dict[str, jax.Array] | None:
    """Each swept field's value per trial ([trials] float32), or None for a plain run."""
    sweep = run_cfg.sweep
    if not sweep.fields:
        return None
    combos = sweep.combinations
    return {
        f: jnp.asarray([c[f] for c in combos for _ in range(run_cfg.seeds)], jnp.float32)
        for f in sweep.fields
    }


def trials(run_cfg) -> list[dict]:
    """What each trial is: ``{"trial": t, "seed": s, "algo.FIELD": value, ...}``."""
    return [
        {"trial": v * run_cfg.seeds + s, "seed": s, **{f"algo.{k}": x for k, x in combo.items()}}
        for v, combo in enumerate(run_cfg.sweep.combinations)
        for s in range(run_cfg.seeds)
    ]


def with_values(cfg, values: dict | None):
    """``cfg`` with the swept fields replaced by ``values`` (traced scalars), its own checks not
    run again (they ran on every value when the sweep was built, ``config.build_sweep``)."""
    if not values:
        return cfg
    out = object.__new__(type(cfg))
    out.__dict__.update(cfg.__dict__)
    out.__dict__.update(values)
    return out


def init_fn(algo, cfg, env, swept: bool):
    """A trial's initialisation: key -> state, or (key, values) -> state for a swept run."""
    if not swept:
        return lambda key: algo.init(cfg, env, key)
    return lambda key, values: algo.init(with_values(cfg, values), env, key)


def chunk_fn(algo, cfg, env, num: int, swept: bool):
    """A trial's chunk of ``num`` iterations: (state, start, total) -> (state, metrics), or
    (state, values, start, total) -> the same for a swept run."""
    from rlbench.training import make_chunk

    if not swept:
        return make_chunk(algo, cfg, env, num)
    return lambda state, values, start, total: make_chunk(algo, with_values(cfg, values), env, num)(
        state, start, total
    )


def trial_inputs(run_cfg) -> tuple:
    """What every trial's initialisation takes: (keys,) for a plain run, (keys, values) for a
    swept one (leaves [trials, ...])."""
    values = trial_values(run_cfg)
    keys = trial_keys(run_cfg)
    return (keys,) if values is None else (keys, values)


def init_over_trials(algo, cfg, env, batched: int):
    """Every trial's initialisation, vmapped (``over_seeds``): the ``trial_inputs`` of a plain
    (``batched`` 1) or swept (2) run -> state with leaves [trials, ...]."""
    from rlbench.core.parallel import over_seeds

    return over_seeds(init_fn(algo, cfg, env, swept=batched == 2), batched)


def state_like(algo, cfg, env, run_cfg):
    """Every trial's state as shapes and dtypes: ``jax.eval_shape`` of the initialisation,
    traced, never compiled (what a checkpoint or policy file is read into)."""
    inputs = trial_inputs(run_cfg)
    return jax.eval_shape(init_over_trials(algo, cfg, env, len(inputs)), *inputs)


def summary(run_cfg, final_per_trial: list) -> dict:
    """summary.json's account of a swept run ({} for a plain run): the trial count, the swept
    values, what each trial is (``final_return_per_seed`` lists the trials in this order) and,
    per combination of values, its seeds' final returns (null: diverged) with their mean and
    standard deviation over the seeds that did not diverge."""
    import numpy as np

    if not run_cfg.sweep.fields:
        return {}
    per_value = []
    for v, combo in enumerate(run_cfg.sweep.combinations):
        finals = final_per_trial[v * run_cfg.seeds : (v + 1) * run_cfg.seeds]
        ok = np.asarray([x for x in finals if x is not None], float)
        per_value.append(
            {
                "values": {f"algo.{k}": x for k, x in combo.items()},
                "final_returns": finals,
                "final_return_mean": float(ok.mean()) if ok.size else None,
                "final_return_std": float(ok.std()) if ok.size else None,
            }
        )
    sweep = {**run_cfg.sweep.as_dict(), "trials": trials(run_cfg), "per_value": per_value}
    return {"trials": run_cfg.trials, "sweep": sweep}
