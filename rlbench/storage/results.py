"""Reading and writing a run directory's files (``rlbench.storage.layout`` names them): the
policy file (each seed's final acting parameters alone: small enough to copy off a GPU host when
the checkpoint, with its replay buffers, is not), the summary, config.yaml with its command, and,
from ``files`` and ``metrics``, the atomic writers, JSON and the metrics. A file that is missing,
empty or damaged is a ``RunFileError`` naming it.
"""

from __future__ import annotations

import os

import numpy as np

from rlbench.storage import layout
from rlbench.storage.files import (  # noqa: F401 - the run directory's file API, in one place
    RunFileError,
    _first_line,
    _read_bytes,
    atomic_path,
    atomic_write,
    atomic_write_bytes,
    read_json,
    write_json,
    write_png,
)
from rlbench.storage.metrics import (  # noqa: F401
    METRICS_FILES,
    evaluated,
    final_returns,
    mask_diverged,
    metrics_csv,
    metrics_path,
    no_return,
    no_return_per_value,
    per_value_seeds,
    read_metrics,
    summarize,
)

POLICY_FILE = layout.POLICY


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


def read_summary(run_dir: str) -> dict:
    path = os.path.join(run_dir, layout.SUMMARY)
    s = read_json(path)
    missing = [k for k in ("algo", "env", "seeds", "final_return_per_seed") if k not in s]
    if missing:
        raise RunFileError(f"{path}: not an rlbench summary (missing {missing})")
    return s


def config_yaml(d: dict) -> str:
    """A config dict (``rlbench.config.config_dict``) as config.yaml text."""
    import yaml

    return yaml.safe_dump(d, sort_keys=False)


COMMAND_PREFIX = "# command: "


def write_config(run_dir: str, config_text: str, command: str = "") -> None:
    """config.yaml, headed by the command that started the run (a YAML comment)."""
    head = f"{COMMAND_PREFIX}{command}\n" if command else ""
    atomic_write(os.path.join(run_dir, layout.CONFIG), head + config_text)


def read_config(run_dir: str) -> dict:
    """config.yaml as a dict, or a RunFileError naming it."""
    import yaml

    path = os.path.join(run_dir, layout.CONFIG)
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
        with open(os.path.join(run_dir, layout.CONFIG)) as f:
            head = f.readline()
        if head.startswith(COMMAND_PREFIX):
            first = head[len(COMMAND_PREFIX) :].strip()
    except OSError:
        pass
    try:
        earlier = read_json(os.path.join(run_dir, layout.SUMMARY)).get("resumed", [])
    except RunFileError:
        earlier = []
    now = datetime.now(UTC).isoformat(timespec="seconds")
    return {"command": first, "resumed": [*earlier, {"command": command, "date": now}]}
