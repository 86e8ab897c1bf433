"""The registry of algorithms: ``register`` adds one (rlbench's own register in
``rlbench.algos``; a package of one's own through an entry point or RLBENCH_ALGORITHMS), and
``algorithms`` reads it with every registration loaded."""

from __future__ import annotations

from dataclasses import dataclass

from rlbench.config.checks import ConfigError


@dataclass(frozen=True)
class Algorithm:
    """One entry of the registry of algorithms: its command-line name, its config record (a
    frozen dataclass with ``total_steps``, validated in ``__post_init__``), the module that
    implements it (imported when first used; the protocol is in ``rlbench.training``), and:

    fixed: (field, value) pairs its name implies (ppo_base: PPO's config with variant=base);
    schema: the name of another algorithm whose command-line schema it composes from, with a
      YAML of its own in a config group (ppo_base), or None for a schema of its own config;
    label: how reports name it; sizes: the options that size its memory, named when a run does
      not fit the device; quick: ("key=value", ...) overrides ``experiment=quick`` applies to it
      where configs/experiment_algo/ has no quick file for it (an algorithm from outside)."""

    name: str
    config: type
    module: str
    fixed: tuple = ()
    schema: str | None = None
    label: str = ""
    sizes: tuple = ("num_envs",)
    quick: tuple = ()

    def load(self):
        import importlib

        return importlib.import_module(self.module)


ALGORITHMS: dict[str, Algorithm] = {}  # the live registry: register() adds, algorithms() reads
PLUGIN_GROUP = "rlbench.algorithms"  # entry points a package declares to register its own
PLUGIN_ENV = "RLBENCH_ALGORITHMS"  # comma-separated modules to import for their registrations
_plugins_loaded = False


def register(
    name: str,
    config: type,
    module: str,
    *,
    fixed: tuple = (),
    schema: str | None = None,
    label: str = "",
    sizes: tuple = ("num_envs",),
    quick: dict | None = None,
) -> Algorithm:
    """Add an algorithm to the registry (``rlbench.register``): ``algo=NAME`` then trains it with
    ``python -m rlbench.run``, and studies, evaluation, reports and memory checks find it here.
    ``quick``: the sizes ``experiment=quick`` gives it ({"total_steps": 4000, "algo.num_envs":
    4, ...}); without them ``experiment=quick algo=NAME`` is refused. Registering the same entry
    again is a no-op; another entry under a taken name is refused."""
    import dataclasses as _dc

    if not (isinstance(name, str) and name.isidentifier()):
        raise ConfigError(
            f"register: name must be an identifier (letters, digits, _); got {name!r}"
        )
    if not (_dc.is_dataclass(config) and isinstance(config, type)):
        raise ConfigError(f"register({name!r}): config must be a dataclass type; got {config!r}")
    if "total_steps" not in {f.name for f in _dc.fields(config)}:
        raise ConfigError(f"register({name!r}): {config.__name__} needs a total_steps field")
    sized = tuple(f"{k}={_override_value(v)}" for k, v in (quick or {}).items())
    entry = Algorithm(
        name, config, module, tuple(fixed), schema, label or name, tuple(sizes), sized
    )
    if name in ALGORITHMS and ALGORITHMS[name] != entry:
        raise ConfigError(
            f"register: algo={name} is already registered (by {ALGORITHMS[name].module})"
        )
    ALGORITHMS[name] = entry
    return entry


def _override_value(v) -> str:
    """A Python value as a hydra override's value: true/false, [a,b], or the value itself."""
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, list | tuple):
        return "[" + ",".join(_override_value(x) for x in v) + "]"
    return str(v)


def load_plugins() -> None:
    """Import, once, what registers algorithms: rlbench's own (``rlbench.algos``), then from
    outside rlbench the modules named in RLBENCH_ALGORITHMS (child processes inherit it) and the
    entry points of group rlbench.algorithms (an entry point may name a module or a function to
    call)."""
    global _plugins_loaded
    if _plugins_loaded:
        return
    _plugins_loaded = True
    import importlib
    import importlib.metadata
    import os

    importlib.import_module("rlbench.algos")  # the built-in registrations, by name like plugins'

    for point in importlib.metadata.entry_points(group=PLUGIN_GROUP):
        loaded = point.load()
        if callable(loaded):
            loaded()
    for name in filter(None, (m.strip() for m in os.environ.get(PLUGIN_ENV, "").split(","))):
        try:
            importlib.import_module(name)
        except ImportError as e:
            raise ConfigError(f"{PLUGIN_ENV}: cannot import {name!r} ({e})") from None


def algorithms() -> dict[str, Algorithm]:
    """The registry, with every plugin's algorithms loaded."""
    load_plugins()
    return ALGORITHMS


def algo_names() -> tuple[str, ...]:
    return tuple(algorithms())
