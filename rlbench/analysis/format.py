"""How a return is written in tables (``ret``), and the finite entries of an array."""

from __future__ import annotations

import numpy as np


def ret(x: float) -> str:
    """A return as the tables print it: whole numbers, but one decimal where it is near zero
    (a quick run's -1.0 and -0.4 are not "-1" and "-0")."""
    x = float(x) + 0.0  # no negative zero
    return f"{x:,.1f}" if abs(x) < 100 else f"{x:,.0f}"


def finite(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, float)
    return x[np.isfinite(x)]
