"""JAX's persistent compilation cache, turned on by the entry points that compile (``enable``):
where it lives (``cache_dir``), and whether a compile was a load from it (``hits``)."""

from __future__ import annotations

import os

CACHE_ENV = "RLBENCH_COMPILATION_CACHE"  # a directory, or "off"


def cache_dir() -> str | None:
    """Where compiled programs are kept between runs: $RLBENCH_COMPILATION_CACHE, JAX's own
    $JAX_COMPILATION_CACHE_DIR, or ~/.cache/rlbench/xla; None where turned off."""
    chosen = os.environ.get(CACHE_ENV) or os.environ.get("JAX_COMPILATION_CACHE_DIR")
    if chosen == "off":
        return None
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return chosen or os.path.join(base, "rlbench", "xla")


def enable() -> str | None:
    """Turn the cache on at ``cache_dir()`` (off where that is None); -> its directory."""
    import jax

    path = cache_dir()
    if path is None:
        jax.config.update("jax_enable_compilation_cache", False)
        return None
    try:
        os.makedirs(path, exist_ok=True)
    except OSError:
        return None
    jax.config.update("jax_compilation_cache_dir", path)
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 1.0)
    return path


hits = [0]  # loads from the cache so far in this process (``listen`` counts them)


def _count(event: str, **_):
    if event == "/jax/compilation_cache/cache_hits":
        hits[0] += 1


def listen() -> None:
    import jax

    if not getattr(listen, "done", False):
        jax.monitoring.register_event_listener(_count)
        listen.done = True
