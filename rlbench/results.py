"""Reading and writing a run directory's files. Every file is written to a temporary name and
renamed into place, so a crash leaves either the old file or the new one, never half of one; files
are readable by everyone the umask allows (0644 by default). A file that is missing, empty or
damaged is reported as a ``RunFileError`` naming it.

Layout: config.yaml, metrics.csv (one row per seed and iteration; ``metrics.csv.gz`` in committed
results), summary.json, run.log, tb/seed_<i>/, checkpoint/ (orbax), policy.msgpack (each seed's
final acting parameters alone: small enough to copy off a GPU host when the checkpoint, with its
replay buffers, is not), gymnasium_eval.json, videos/.
"""

from __future__ import annotations

import csv
import gzip
import io
import json
import lzma
import math
import os
import tempfile

import numpy as np

POLICY_FILE = "policy.msgpack"
# a run writes metrics.csv; a committed copy is compressed (.xz, or .gz in older records)
METRICS_FILES = ("metrics.csv", "metrics.csv.xz", "metrics.csv.gz")


class RunFileError(ValueError):
    """A run directory's file is missing, empty, damaged or does not match the run."""


def _file_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def atomic_write(path: str, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_bytes(path: str, data: bytes) -> None:
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=".tmp-")
    try:
        os.fchmod(fd, _file_mode())  # mkstemp makes 0600; results are meant to be shared
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def atomic_path(path: str) -> tuple[str, callable]:
    """For writers that want a file name (video encoders, matplotlib): a temporary name beside
    ``path`` with the same extension, and a function that moves it into place."""
    root, ext = os.path.splitext(path)
    tmp = f"{os.path.dirname(root) or '.'}/.tmp-{os.path.basename(root)}-{os.getpid()}{ext}"

    def commit():
        os.chmod(tmp, _file_mode())
        os.replace(tmp, path)

    return tmp, commit


def write_png(path: str, image, dpi: int | None = None) -> str:
    """A matplotlib figure (drawn at ``dpi``) or an image [H, W, 3] uint8 as a PNG of at most 256
    colours, written atomically: plots and MuJoCo frames lose nothing to the eye, and the file
    is a third or less of a full-colour one (committed studies keep their figures). -> path."""
    from PIL import Image

    if hasattr(image, "savefig"):
        buf = io.BytesIO()
        image.savefig(buf, dpi=dpi, format="png")
        buf.seek(0)
        image = Image.open(buf)
    else:
        image = Image.fromarray(np.asarray(image))
    palette = image.convert("RGB").quantize(
        colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
    )
    tmp, commit = atomic_path(path)
    try:
        palette.save(tmp, format="PNG", optimize=True)
        commit()
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def write_policy(run_dir: str, policy) -> None:
    """The batched acting parameters (leaves [S, ...]) as flax msgpack."""
    from flax import serialization

    atomic_write_bytes(os.path.join(run_dir, POLICY_FILE), serialization.to_bytes(policy))


def read_policy(run_dir: str, like):
    """policy.msgpack restored into the structure of ``like`` (same tree, leaves [S, ...])."""
    import jax
    from flax import serialization

    path = os.path.join(run_dir, POLICY_FILE)
    data = _read_bytes(path)
    try:
        policy = serialization.from_bytes(like, data)
    except Exception as e:  # noqa: BLE001 - msgpack and flax raise many kinds
        raise RunFileError(f"{path}: damaged or not this run's policy ({_first_line(e)})") from None
    for got, want in zip(jax.tree.leaves(policy), jax.tree.leaves(like), strict=True):
        if tuple(np.shape(got)) != tuple(want.shape):
            raise RunFileError(
                f"{path}: holds arrays of shape {np.shape(got)} where this run's config.yaml "
                f"needs {tuple(want.shape)} (a policy of another run, environment or seed count)"
            )
    return policy


def _finite_or_none(x):
    """NaN and infinities as JSON null (json.dumps would write the invalid bare NaN)."""
    if isinstance(x, dict):
        return {k: _finite_or_none(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_finite_or_none(v) for v in x]
    if isinstance(x, np.ndarray):
        return _finite_or_none(x.tolist())
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def write_json(path: str, obj) -> None:
    atomic_write(path, json.dumps(_finite_or_none(obj), indent=2, allow_nan=False) + "\n")


def _first_line(e: BaseException) -> str:
    text = str(e).strip().splitlines()
    return text[0] if text else type(e).__name__


def _read_bytes(path: str) -> bytes:
    try:
        with open(path, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        raise RunFileError(f"{path}: no such file") from None
    except OSError as e:
        raise RunFileError(f"{path}: cannot be read ({e.strerror})") from None
    if not data:
        raise RunFileError(f"{path}: empty file")
    return data


def read_json(path: str) -> dict:
    try:
        out = json.loads(_read_bytes(path))
    except (ValueError, UnicodeDecodeError) as e:
        if isinstance(e, RunFileError):
            raise
        raise RunFileError(f"{path}: not valid JSON ({_first_line(e)})") from None
    if not isinstance(out, dict):
        raise RunFileError(f"{path}: expected a JSON object, found {type(out).__name__}")
    return out


def read_summary(run_dir: str) -> dict:
    path = os.path.join(run_dir, "summary.json")
    s = read_json(path)
    missing = [k for k in ("algo", "env", "seeds", "final_return_per_seed") if k not in s]
    if missing:
        raise RunFileError(f"{path}: not an rlbench summary (missing {missing})")
    return s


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


def config_yaml(d: dict) -> str:
    """A config dict (``rlbench.config.config_dict``) as config.yaml text."""
    import yaml

    return yaml.safe_dump(d, sort_keys=False)


COMMAND_PREFIX = "# command: "


def write_config(run_dir: str, config_text: str, command: str = "") -> None:
    """config.yaml, headed by the command that started the run (a YAML comment)."""
    head = f"{COMMAND_PREFIX}{command}\n" if command else ""
    atomic_write(os.path.join(run_dir, "config.yaml"), head + config_text)


def read_config(run_dir: str) -> dict:
    """config.yaml as a dict, or a RunFileError naming it."""
    import yaml

    path = os.path.join(run_dir, "config.yaml")
    try:
        d = yaml.safe_load(_read_bytes(path))
    except yaml.YAMLError as e:
        raise RunFileError(f"{path}: not valid YAML ({_first_line(e)})") from None
    if not isinstance(d, dict) or "algo" not in d:
        raise RunFileError(f"{path}: not an rlbench run configuration")
    return d


def commands(run_dir: str, command: str, resume: bool) -> dict:
    """summary.json's ``command`` (the one that started the run, kept across resumes) and
    ``resumed`` (each later command with its date)."""
    from datetime import UTC, datetime

    if not resume:
        return {"command": command, "resumed": []}
    first = command
    try:
        with open(os.path.join(run_dir, "config.yaml")) as f:
            head = f.readline()
        if head.startswith(COMMAND_PREFIX):
            first = head[len(COMMAND_PREFIX) :].strip()
    except OSError:
        pass
    try:
        earlier = read_json(os.path.join(run_dir, "summary.json")).get("resumed", [])
    except RunFileError:
        earlier = []
    now = datetime.now(UTC).isoformat(timespec="seconds")
    return {"command": first, "resumed": [*earlier, {"command": command, "date": now}]}
