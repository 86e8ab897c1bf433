"""Reading and writing a run directory. Every file is written to a temporary name and renamed
into place, so a crash leaves either the old file or the new one, never half of one.

Layout: config.yaml, metrics.csv (one row per seed and iteration), summary.json, tb/seed_<i>/,
checkpoint/ (orbax), policy.msgpack (each seed's final acting parameters alone: small enough to copy
off a GPU host when the checkpoint, with its replay buffers, is not).
"""

from __future__ import annotations

import csv
import io
import json
import os
import tempfile

import numpy as np


def atomic_write(path: str, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_bytes(path: str, data: bytes) -> None:
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=".tmp-")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


POLICY_FILE = "policy.msgpack"


def write_policy(run_dir: str, policy) -> None:
    """The batched acting parameters (leaves [S, ...]) as flax msgpack."""
    from flax import serialization

    atomic_write_bytes(os.path.join(run_dir, POLICY_FILE), serialization.to_bytes(policy))


def read_policy(run_dir: str, like):
    """policy.msgpack restored into the structure of ``like`` (same tree, leaves [S, ...])."""
    from flax import serialization

    with open(os.path.join(run_dir, POLICY_FILE), "rb") as f:
        return serialization.from_bytes(like, f.read())


def write_json(path: str, obj) -> None:
    atomic_write(path, json.dumps(obj, indent=2, default=_json_default) + "\n")


def _json_default(x):
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    raise TypeError(f"not JSON serialisable: {type(x)}")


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
            w.writerow([s, i, *(_fmt(metrics[n][s, i]) for n in names)])
    return buf.getvalue()


def _fmt(x) -> str:
    x = float(x)
    return "nan" if np.isnan(x) else repr(x)


def read_metrics(run_dir: str) -> dict[str, np.ndarray]:
    """metrics.csv back into leaves [S, I]."""
    with open(os.path.join(run_dir, "metrics.csv")) as f:
        rows = list(csv.DictReader(f))
    seeds = 1 + max(int(r["seed"]) for r in rows)
    iters = 1 + max(int(r["iteration"]) for r in rows)
    names = [k for k in rows[0] if k not in ("seed", "iteration")]
    out = {n: np.full((seeds, iters), np.nan) for n in names}
    for r in rows:
        s, i = int(r["seed"]), int(r["iteration"])
        for n in names:
            out[n][s, i] = float(r[n])
    return out


def read_json(path: str) -> dict:
    with open(path) as f:
        return json.load(f)


def read_summary(run_dir: str) -> dict:
    return read_json(os.path.join(run_dir, "summary.json"))


def evaluated(metrics: dict[str, np.ndarray]) -> np.ndarray:
    """Per seed: whether any deterministic evaluation ran, i.e. whether ``final_returns`` is an
    evaluation rather than the training-episode mean. [S] bool."""
    ev = np.asarray(metrics["eval_return"], dtype=np.float64)
    return np.isfinite(ev).any(axis=1)


def final_returns(metrics: dict[str, np.ndarray]) -> np.ndarray:
    """Per seed: the last deterministic evaluation (the training return where none ran). [S]."""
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
