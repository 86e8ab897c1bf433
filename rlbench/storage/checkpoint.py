"""Whole-run checkpoints with orbax: the batched training state (parameters, optimiser states,
replay buffers, environment states, keys), the metrics so far, the next iteration, the wall
clock spent. Each save goes to a new step directory (orbax
writes it under a temporary name and renames it when complete); the previous one is removed only
after that, so a failed save (a full disk) leaves the last complete checkpoint as it was.
``checkpoint/config.yaml`` records the configuration the state was made under, so that a run
whose ``config.yaml`` was edited afterwards is refused on resume instead of failing mid-restore."""

from __future__ import annotations

import errno
import os
import shutil

import numpy as np

from rlbench.storage import layout
from rlbench.storage.results import RunFileError, atomic_write

CONFIG_FILE = layout.CONFIG


def _checkpointer():
    import absl.logging
    import orbax.checkpoint as ocp

    # orbax logs every save at INFO, and a failed write as a traceback from its writer thread
    # before raising it here; rlbench reports the error itself, in one line
    absl.logging.set_verbosity(absl.logging.FATAL)
    return ocp.StandardCheckpointer()


def _steps(directory: str) -> list[int]:
    if not os.path.isdir(directory):
        return []
    return sorted(
        int(n[5:]) for n in os.listdir(directory) if n.startswith("step_") and n[5:].isdigit()
    )


def exists(directory: str) -> bool:
    """Whether ``directory`` holds a complete checkpoint (orbax's unfinished saves do not count)."""
    return bool(_steps(directory))


def latest(directory: str) -> str | None:
    steps = _steps(directory)
    return os.path.join(os.path.abspath(directory), f"step_{steps[-1]}") if steps else None


def save(directory: str, state, metrics: dict, next_iteration: int, wall: dict, config_text: str):
    """Write a new complete checkpoint, then remove the older ones. On failure (a full disk) the
    partial save is removed and the error raised; older checkpoints are untouched."""
    os.makedirs(directory, exist_ok=True)
    atomic_write(os.path.join(directory, CONFIG_FILE), config_text)
    item = {
        "state": _nonempty_leaves(state),
        "metrics": {k: np.asarray(v) for k, v in metrics.items()},
        "next_iteration": np.asarray(next_iteration, np.int64),
        "wall": {k: np.asarray(v, np.float64) for k, v in wall.items()},
    }
    final = os.path.join(os.path.abspath(directory), f"step_{next_iteration}")
    # a step saved again (a resumed run stopped at once) is written beside the old one first
    path = final + ".new" if os.path.exists(final) else final
    try:
        ckpt = _checkpointer()
        ckpt.save(path, item)
        ckpt.wait_until_finished()
    except BaseException as e:
        for name in os.listdir(directory):
            full = os.path.join(directory, name)
            if full.startswith(path) and full != final:
                shutil.rmtree(full, ignore_errors=True)
        if path == final:
            shutil.rmtree(final, ignore_errors=True)
        if "No space left on device" in str(e):  # tensorstore reports it as a ValueError
            raise OSError(errno.ENOSPC, "No space left on device", path) from None
        raise
    if path != final:
        shutil.rmtree(final)
        os.replace(path, final)
    for old in _steps(directory):
        if old != next_iteration:
            shutil.rmtree(os.path.join(directory, f"step_{old}"), ignore_errors=True)


def _metadata_tree(path: str):
    meta = _checkpointer().metadata(path)
    return meta.item_metadata if hasattr(meta, "item_metadata") else meta


def check(directory: str, state_like, config_text: str) -> None:
    """Refuse, before anything compiles, a checkpoint written under another configuration than
    ``config_text`` or whose arrays the configuration does not describe (another seed count,
    algorithm or size), naming the file."""
    path = latest(directory)
    if path is None:
        raise RunFileError(f"{directory}: no complete checkpoint")
    saved_config = os.path.join(directory, CONFIG_FILE)
    try:
        with open(saved_config) as f:
            same = f.read() == config_text
    except OSError:
        same = False
    if not same:
        raise RunFileError(
            f"{saved_config}: the checkpoint was written under another configuration than the "
            "run's config.yaml (edited since?); restore config.yaml or start a new run"
        )
    try:
        tree = _metadata_tree(path)
        saved = {k: tuple(v.shape) for k, v in tree["state"].items()}
    except Exception as e:  # noqa: BLE001 - orbax, tensorstore and msgpack raise many kinds
        raise RunFileError(f"{path}: damaged checkpoint ({_first_line(e)})") from None
    want = {k: tuple(v.shape) for k, v in _nonempty_leaves(state_like).items()}
    if saved != want:
        diff = sorted(set(saved.items()) ^ set(want.items()))[:2]
        raise RunFileError(
            f"{path}: does not match the run's config.yaml (state arrays differ, e.g. {diff})"
        )


def restore(directory: str, state_like):
    """-> (state, metrics, next_iteration, wall) from the newest complete checkpoint."""
    import jax

    path = latest(directory)
    if path is None:
        raise RunFileError(f"{directory}: no complete checkpoint")
    try:
        tree = _metadata_tree(path)
        target = {
            "state": {
                k: jax.ShapeDtypeStruct(v.shape, v.dtype)
                for k, v in _nonempty_leaves(state_like).items()
            },
            "metrics": {k: _abstract(v) for k, v in tree["metrics"].items()},
            "next_iteration": jax.ShapeDtypeStruct((), np.int64),
            "wall": {k: jax.ShapeDtypeStruct((), np.float64) for k in tree["wall"].keys()},
        }
        item = _checkpointer().restore(path, target)
    except Exception as e:  # noqa: BLE001
        raise RunFileError(f"{path}: damaged checkpoint ({_first_line(e)})") from None
    metrics = {k: np.asarray(v) for k, v in item["metrics"].items()}
    wall = {k: float(v) for k, v in item["wall"].items()}
    leaves, treedef = jax.tree.flatten(state_like)
    # a zero-size leaf was not saved; ``state_like`` may be abstract (jax.eval_shape), so rebuild it
    # (only those: a default built for every leaf would allocate a second buffer-sized array)
    saved = item["state"]
    restored = [
        saved[str(i)] if str(i) in saved else np.zeros(leaf.shape, leaf.dtype)
        for i, leaf in enumerate(leaves)
    ]
    state = jax.tree.unflatten(treedef, [np.asarray(x) for x in restored])
    return state, metrics, int(item["next_iteration"]), wall


def _first_line(e: BaseException) -> str:
    text = str(e).strip().splitlines()
    return text[0][:200] if text else type(e).__name__


def _nonempty_leaves(state) -> dict:
    """Leaves by position, without zero-size arrays (orbax refuses them; they carry no data)."""
    import jax

    return {str(i): x for i, x in enumerate(jax.tree.leaves(state)) if x.size > 0}


def _abstract(meta):
    import jax

    return jax.ShapeDtypeStruct(tuple(meta.shape), meta.dtype)
