"""Whole-run checkpoints with orbax: the batched training state (parameters, optimiser states,
replay buffers, environment states, keys), the metrics so far, the next iteration and the wall
clock spent. Each save goes to a new step directory (orbax writes it under a temporary name and
renames it when complete); the previous one is removed only after that."""

from __future__ import annotations

import os
import shutil

import numpy as np


def _checkpointer():
    import absl.logging
    import orbax.checkpoint as ocp

    absl.logging.set_verbosity(absl.logging.WARNING)  # orbax logs every save at INFO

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


def save(directory: str, state, metrics: dict, next_iteration: int, wall: dict) -> None:

    os.makedirs(directory, exist_ok=True)
    item = {
        "state": _nonempty_leaves(state),
        "metrics": {k: np.asarray(v) for k, v in metrics.items()},
        "next_iteration": np.asarray(next_iteration, np.int64),
        "wall": {k: np.asarray(v, np.float64) for k, v in wall.items()},
    }
    path = os.path.join(os.path.abspath(directory), f"step_{next_iteration}")
    if os.path.exists(path):
        shutil.rmtree(path)
    ckpt = _checkpointer()
    ckpt.save(path, item)
    ckpt.wait_until_finished()
    for old in _steps(directory):
        if old != next_iteration:
            shutil.rmtree(os.path.join(directory, f"step_{old}"), ignore_errors=True)


def restore(directory: str, state_like):
    """-> (state, metrics, next_iteration, wall) from the newest complete checkpoint."""
    import jax

    steps = _steps(directory)
    if not steps:
        raise FileNotFoundError(f"no checkpoint under {directory}")
    path = os.path.join(os.path.abspath(directory), f"step_{steps[-1]}")
    ckpt = _checkpointer()
    meta = ckpt.metadata(path)
    tree = meta.item_metadata if hasattr(meta, "item_metadata") else meta
    metric_names = list(tree["metrics"].keys())
    target = {
        "state": {
            k: jax.ShapeDtypeStruct(v.shape, v.dtype)
            for k, v in _nonempty_leaves(state_like).items()
        },
        "metrics": {k: _abstract(tree["metrics"][k]) for k in metric_names},
        "next_iteration": jax.ShapeDtypeStruct((), np.int64),
        "wall": {k: jax.ShapeDtypeStruct((), np.float64) for k in tree["wall"].keys()},
    }
    item = ckpt.restore(path, target)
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
    state = jax.tree.unflatten(treedef, [jax.numpy.asarray(x) for x in restored])
    return state, metrics, int(item["next_iteration"]), wall


def _nonempty_leaves(state) -> dict:
    """Leaves by position, without zero-size arrays (orbax refuses them; they carry no data)."""
    import jax

    return {str(i): x for i, x in enumerate(jax.tree.leaves(state)) if x.size > 0}


def _abstract(meta):
    import jax

    return jax.ShapeDtypeStruct(tuple(meta.shape), meta.dtype)
