"""The checks configuration records run on themselves: each refusal names the field and what
is allowed (``ConfigError``)."""

from __future__ import annotations

import math
from dataclasses import fields

from rlbench.runtime.entry import UserError

MAX_STEPS = 2**31 - 1  # environment steps per seed: the counters in the jitted state are int32
MAX_ITERATIONS = 1_000_000  # logged iterations per seed: rows of metrics.csv per seed


class ConfigError(UserError, ValueError):
    """A configuration value outside what is allowed."""

    prefix = "invalid configuration: "


def require(ok: bool, name: str, allowed: str, value) -> None:
    if not ok:
        raise ConfigError(f"{name} must be {allowed}; got {value!r}")


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _check_types(obj) -> None:
    """Reject values of the wrong type and non-finite numbers; the type is the field's annotation
    (a string: this module uses postponed annotations)."""
    for f in fields(obj):
        value, kind = getattr(obj, f.name), f.type
        name = f"{obj.PREFIX}{f.name}"
        if kind == "bool":
            require(isinstance(value, bool), name, "true or false", value)
        elif kind == "int":
            require(_is_int(value), name, "an integer", value)
        elif kind in ("float", "float | None"):
            if value is None and kind == "float | None":
                continue
            require(_is_number(value), name, "a number" + (" or null" * (kind != "float")), value)
            require(math.isfinite(value), name, "a finite number", value)
        elif kind == "str":
            require(isinstance(value, str), name, "a string", value)


def _positive(obj, *names: str) -> None:
    for n in names:
        require(getattr(obj, n) > 0, f"{obj.PREFIX}{n}", "> 0", getattr(obj, n))


def _at_least_zero(obj, *names: str) -> None:
    for n in names:
        require(getattr(obj, n) >= 0, f"{obj.PREFIX}{n}", ">= 0", getattr(obj, n))


def _unit(obj, *names: str) -> None:
    for n in names:
        v = getattr(obj, n)
        require(0.0 <= v <= 1.0, f"{obj.PREFIX}{n}", "in [0, 1]", v)


def _one_of(obj, name: str, allowed) -> None:
    v = getattr(obj, name)
    require(v in allowed, f"{obj.PREFIX}{name}", f"one of {list(allowed)}", v)


def _widths(obj, *names: str) -> None:
    for n in names:
        v = getattr(obj, n)
        ok = isinstance(v, tuple | list) and len(v) > 0 and all(_is_int(w) and w > 0 for w in v)
        require(ok, f"{obj.PREFIX}{n}", "a non-empty list of positive layer widths", v)
        object.__setattr__(obj, n, tuple(v))


def _steps(obj, per_iteration: int) -> None:
    """total_steps within the int32 counters and at most MAX_ITERATIONS logged iterations."""
    p = obj.PREFIX
    require(obj.total_steps <= MAX_STEPS, f"{p}total_steps", f"<= {MAX_STEPS:,}", obj.total_steps)
    require(
        obj.total_steps // per_iteration <= MAX_ITERATIONS,
        f"{p}total_steps",
        f"at most {MAX_ITERATIONS:,} iterations of {per_iteration:,} steps",
        obj.total_steps,
    )
