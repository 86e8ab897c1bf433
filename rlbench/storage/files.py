"""Files written whole or not at all, and read back checked: every file is written to a
temporary name and renamed into place, so a crash leaves either the old file or the new one,
never half of one; files are readable by everyone the umask allows (0644 by default). A file
that is missing, empty or damaged is a ``RunFileError`` naming it."""

from __future__ import annotations

import io
import json
import math
import os
import tempfile

import numpy as np

from rlbench.runtime.entry import UserError


class RunFileError(UserError, ValueError):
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
