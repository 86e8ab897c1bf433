"""A run's metrics (``metrics.csv``: one row per seed and iteration; committed copies ``.xz``, or
``.gz`` in older records): written with every float32 in its shortest exact form, read back
into leaves [seeds, iterations], and summarised into a run's final returns and rates."""

from __future__ import annotations

import csv
import gzip
import io
import lzma
import os

import numpy as np

from rlbench.storage import layout
from rlbench.storage.files import RunFileError, _first_line, _read_bytes

# a run writes metrics.csv; a committed copy is compressed (.xz, or .gz in older records)
METRICS_FILES = (layout.METRICS, *layout.METRICS_COMPRESSED)


def mask_diverged(metrics: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """NaN out every metric of a seed from the iteration at which it diverged (leaves [S, I])."""
    diverged = np.asarray(metrics["diverged"]).astype(bool)
    out = {}
    for k, v in metrics.items():
        v = np.asarray(v, dtype=np.float64)
        keep = k in ("diverged", "env_steps", "wall_seconds")
        out[k] = v if keep else np.where(diverged, np.nan, v)
    return out


def metrics_csv(metrics: dict[str, np.ndarray]) -> str:
    """One row per seed and iteration; leaves [S, I]."""
    names = sorted(metrics)
    seeds, iters = np.asarray(metrics[names[0]]).shape
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["seed", "iteration", *names])
    for s in range(seeds):
        for i in range(iters):
            w.writerow([s, i, *(_fmt(metrics[n][s, i], n) for n in names)])
    return buf.getvalue()


def _fmt(x, name: str = "") -> str:
    """A metric as text: a float32 value (every metric the device computes) by its shortest
    float32 form, which reads back to the same float32; wall-clock seconds to the millisecond."""
    x = float(x)
    if np.isnan(x):
        return "nan"
    if name == "wall_seconds":
        return repr(round(x, 3))
    single = np.float32(x)
    return str(single) if float(single) == x else repr(x)


def metrics_path(run_dir: str) -> str:
    """The run's metrics file: ``metrics.csv``, or a compressed copy (``.xz``, ``.gz``)."""
    for name in METRICS_FILES:
        path = os.path.join(run_dir, name)
        if os.path.exists(path):
            return path
    return os.path.join(run_dir, METRICS_FILES[0])


def read_metrics(run_dir: str) -> dict[str, np.ndarray]:
    """metrics.csv (or a compressed copy) back into leaves [S, I]."""
    path = metrics_path(run_dir)
    data = _read_bytes(path)
    try:
        if path.endswith(".xz"):
            data = lzma.decompress(data)
        elif path.endswith(".gz"):
            data = gzip.decompress(data)
        text = data.decode("utf-8")
        rows = list(csv.DictReader(io.StringIO(text)))
        if not rows:
            raise ValueError("a header and no rows")
        seeds = 1 + max(int(r["seed"]) for r in rows)
        iters = 1 + max(int(r["iteration"]) for r in rows)
        names = [k for k in rows[0] if k not in ("seed", "iteration")]
        out = {n: np.full((seeds, iters), np.nan) for n in names}
        for r in rows:
            s, i = int(r["seed"]), int(r["iteration"])
            for n in names:
                out[n][s, i] = float(r[n])
    except (ValueError, KeyError, TypeError, OSError, EOFError, lzma.LZMAError) as e:
        raise RunFileError(f"{path}: not an rlbench metrics file ({_first_line(e)})") from None
    # every metric but the wall-clock is a float32 the device computed (or a whole count), written
    # in its shortest form: read back as that float32's exact value
    out = {n: v if n == "wall_seconds" else _as_written(v) for n, v in out.items()}
    for key in ("eval_return", "diverged", "env_steps"):
        if key not in out:
            raise RunFileError(f"{path}: not an rlbench metrics file (no {key!r} column)")
    return out


def _as_written(v: np.ndarray) -> np.ndarray:
    """Parsed metric values as the numbers ``_fmt`` wrote: whole numbers as they are (counters
    past float32's 2**24 too), others the float32 their shortest form denotes."""
    with np.errstate(invalid="ignore"):
        return np.where(v == np.round(v), v, v.astype(np.float32).astype(np.float64))


def evaluated(metrics: dict[str, np.ndarray]) -> np.ndarray:
    """Per seed: whether any deterministic evaluation ran, i.e. whether ``final_returns`` is an
    evaluation rather than the training-episode mean. [S] bool."""
    ev = np.asarray(metrics["eval_return"], dtype=np.float64)
    return np.isfinite(ev).any(axis=1)


def final_returns(metrics: dict[str, np.ndarray]) -> np.ndarray:
    """Per seed: the last deterministic evaluation (the training return where none ran; NaN for
    a seed that diverged before either). [S]."""
    ev = np.asarray(metrics["eval_return"], dtype=np.float64)
    has_eval = evaluated(metrics)
    out = []
    for s in range(ev.shape[0]):
        if has_eval[s]:
            finite = ev[s][np.isfinite(ev[s])]
            out.append(finite[-1])
        else:
            tr = np.asarray(metrics["return_mean"][s], dtype=np.float64)
            tr = tr[np.isfinite(tr)]
            out.append(tr[-1] if tr.size else np.nan)
    return np.asarray(out)


def no_return(summary: dict) -> str | None:
    """Why a run's summary has no final return, in words, or None where it has one: every seed
    diverged, or (a run stopped early, a SAC warm-up say) no seed had ended a training episode
    or been evaluated yet. Summaries without ``diverged_seeds`` cannot tell the two apart."""
    final = summary["final_return_per_seed"]
    if any(x is not None for x in final):
        return None
    diverged = summary.get("diverged_seeds")
    if diverged is None or len(diverged) == len(final):
        return "every seed diverged"
    return "no return yet (no episode had ended and no evaluation had run)"


PER_TRIAL = ("final_return_per_seed", "episodes_per_seed")  # summary lists with a row per trial


def per_value_seeds(summary: dict) -> list[dict]:
    """Each value (combination) of a swept run, in ``sweep.per_value``'s order, as the summary
    fields of the trials it holds: ``final_return_per_seed``, ``episodes_per_seed`` and
    ``diverged_seeds`` (renumbered from 0), those the summary has; [] for a plain run."""
    seeds = summary["seeds"]
    out = []
    for v in range(len(summary.get("sweep", {}).get("per_value", []))):
        lo, hi = v * seeds, (v + 1) * seeds  # value v holds trials lo ... hi - 1
        own = {k: summary[k][lo:hi] for k in PER_TRIAL if k in summary}
        if "diverged_seeds" in summary:
            own["diverged_seeds"] = [i - lo for i in summary["diverged_seeds"] if lo <= i < hi]
        out.append(own)
    return out


def no_return_per_value(summary: dict) -> list[str | None]:
    """``no_return`` for each value of a swept run (``per_value_seeds``); [] for a plain run."""
    return [no_return(own) for own in per_value_seeds(summary)]


def summarize(metrics: dict, done: int, total: int, steps_per_iteration: int, wall: dict) -> dict:
    """The results part of summary.json from a run's metrics ``[seed, iteration]``: final
    returns (null for a seed that diverged), divergence, episodes, steps and seconds."""
    masked = mask_diverged(metrics)
    final = final_returns(masked)
    diverged = np.asarray(metrics["diverged"]).astype(bool)
    first_div = [int(np.argmax(row)) if row.any() else None for row in diverged]
    finite = final[np.isfinite(final)]
    steps = done * steps_per_iteration
    seeds = final.shape[0]
    return {
        "complete": done >= total,
        "iterations": done,
        "iterations_planned": total,
        "env_steps_per_seed": steps,
        "episodes_per_seed": np.asarray(metrics["episodes"])[:, -1].astype(int).tolist(),
        "final_return_per_seed": [float(x) if np.isfinite(x) else None for x in final],
        "final_return_mean": float(finite.mean()) if finite.size else None,
        "final_return_std": float(finite.std()) if finite.size else None,
        "diverged_seeds": [i for i, d in enumerate(first_div) if d is not None],
        "diverged_at_iteration": first_div,
        "compile_seconds": wall["compile_seconds"],
        "run_seconds": wall["run_seconds"],
        "env_steps_per_second": steps * seeds / max(wall["run_seconds"], 1e-9),
    }
