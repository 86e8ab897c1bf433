"""Hyperparameter values as a batch axis beside the seeds: ``Sweep`` and its checks."""

from __future__ import annotations

from dataclasses import dataclass, fields

from rlbench.config.checks import ConfigError, require
from rlbench.config.fields import option


@dataclass(frozen=True)
class Sweep:
    """Hyperparameter values as a batch axis beside the seeds (``sweep.algo.FIELD=[v1,v2,...]``):
    a trial for every combination of the swept values (a grid, the first field varying slowest)
    and every seed, all in the run's one program. No sweep: one combination, the config's own."""

    fields: tuple = option((), "swept algo fields, in command-line order")
    values: tuple = option((), "per field, its values")

    @property
    def combinations(self) -> list[dict]:
        import itertools

        return [dict(zip(self.fields, c, strict=True)) for c in itertools.product(*self.values)]

    @property
    def size(self) -> int:
        import math

        return math.prod(len(v) for v in self.values)

    def as_dict(self) -> dict:
        """As config.yaml keeps it: ``{"algo": {FIELD: [values]}}``, {} without a sweep."""
        return (
            {"algo": {f: list(v) for f, v in zip(self.fields, self.values, strict=True)}}
            if self.fields
            else {}
        )


def build_sweep(d, spec, algo: dict) -> Sweep:
    """A composed config's ``sweep`` (``{"algo": {FIELD: [values]}}`` or empty) of the registry
    entry ``spec`` (``rlbench.config.registry.Algorithm``) -> Sweep, or a
    ConfigError naming the field: only the algorithm's ``SWEEPABLE`` fields, each a non-empty list
    of distinct numbers every one of which the config's own checks accept."""
    if not d:
        return Sweep()
    require(isinstance(d, dict), "sweep", "sweep.algo.FIELD=[values]", d)
    for key in d:
        require(key == "algo", f"sweep.{key}", "absent: only algo.* fields can be swept", d[key])
    swept = {k: v for k, v in (d.get("algo") or {}).items() if v is not None}
    sweepable = list(getattr(spec.config, "SWEEPABLE", ()))
    fields_, values = [], []
    for name, vals in swept.items():
        where = f"sweep.algo.{name}"
        if name not in {f.name for f in fields(spec.config)}:
            raise ConfigError(
                f"{where} is not an option of algo={spec.name}; sweepable: {sweepable}"
            )
        if name not in sweepable:
            raise ConfigError(
                f"{where}: {name} shapes the program (array sizes or its branches), so its values "
                f"cannot share one; sweepable for algo={spec.name}: {sweepable} (for {name}, one "
                f"run per value: -m algo.{name}=A,B)"
            )
        ok = isinstance(vals, list | tuple) and len(vals) > 0
        ok = ok and all(isinstance(v, int | float) and not isinstance(v, bool) for v in vals)
        require(ok, where, "a non-empty list of numbers, e.g. [1e-4,3e-4]", vals)
        twice = sorted({v for v in vals if list(vals).count(v) > 1})
        require(not twice, where, f"a list of distinct values ({twice} appear twice)", list(vals))
        for v in vals:
            try:
                spec.config(**{**algo, name: float(v)})
            except ConfigError as e:
                raise ConfigError(f"{where}={v}: {e}") from None
        fields_.append(name)
        values.append(tuple(float(v) for v in vals))
    return Sweep(tuple(fields_), tuple(values))
