"""A composed configuration (hydra's, or a run's config.yaml) into its records, and back."""

from __future__ import annotations

from dataclasses import fields

from rlbench.config.checks import ConfigError, require
from rlbench.config.records import RUN_KEYS, EnvConfig, RunConfig
from rlbench.config.registry import algo_names, algorithms
from rlbench.config.sweeps import build_sweep


def build_configs(d: dict) -> tuple:
    """A resolved config dict (``config.yaml`` or hydra's) -> (RunConfig, algorithm config).
    Keys hydra adds that are not part of a run (``resume``, ``preset``, ``total_steps``) are
    ignored. Raises ConfigError naming the field and what is allowed."""
    d = dict(d)
    algo = dict(d.pop("algo", None) or {})
    name = algo.pop("name", None)
    require(name in algorithms(), "algo", f"one of {list(algo_names())}", name)
    spec = algorithms()[name]
    _known(algo, spec.config, f"algo.{{}} is not an option of algo={name}")
    for key, want in spec.fixed:
        require(algo.get(key, want) == want, f"algo.{key}", f"{want!r} for algo={name}", algo[key])
        algo[key] = want
    env = dict(d.pop("env", None) or {})
    _known(env, EnvConfig, "env.{} is not an option")
    preset = d.get("preset") or {}
    if preset.get("name") and preset.get("algos") and name not in preset["algos"]:
        raise ConfigError(
            f"experiment={preset['name']} is a preset of algo={'|'.join(preset['algos'])}; got "
            f"algo={name} (drop experiment= or pick its algorithm)"
        )
    algo_cfg = spec.config(**algo)
    swept = build_sweep(d.get("sweep"), spec, algo)
    run = RunConfig(
        algo=name, env=EnvConfig(**env), sweep=swept, **{k: d[k] for k in RUN_KEYS if k in d}
    )
    return run, algo_cfg


def _known(d: dict, cls, message: str) -> None:
    allowed = [f.name for f in fields(cls)]
    for key in d:
        if key not in allowed:
            raise ConfigError(message.format(key) + f"; allowed: {allowed}")


def config_dict(run_cfg: RunConfig, algo_cfg) -> dict:
    """The resolved configuration as plain data (a run directory's ``config.yaml``)."""
    import dataclasses

    def plain(x):
        return {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(x).items()}

    out = {
        "algo": {"name": run_cfg.algo, **plain(algo_cfg)},
        "env": plain(run_cfg.env),
        **{k: getattr(run_cfg, k) for k in RUN_KEYS},
    }
    if run_cfg.sweep.fields:  # a plain run's config.yaml (and its checkpoint's) is unchanged
        out["sweep"] = run_cfg.sweep.as_dict()
    return out
