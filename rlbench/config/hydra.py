"""Where hydra meets rlbench: the typed schema made from ``rlbench.config``'s dataclasses (so
hydra itself refuses unknown keys and wrong types), ``--help`` generated from their fields and
help lines, composition of command lines, and every refusal as one line naming the field.

The configuration files are the package ``rlbench.configs`` (the top-level ``configs/`` folder,
shipped inside the wheel), so every command runs from an installed package too.
"""

from __future__ import annotations

import dataclasses
import typing
from typing import Any, Optional

from rlbench import config as C
from rlbench.config.fields import CONFIG_MODULE, CONFIG_PATH  # noqa: F401 - this module's API too
from rlbench.runtime.entry import UserError

HYDRA_FLAGS = ("--help", "-h", "--hydra-help", "--cfg", "-c", "--info", "-i", "--version")
HYDRA_FLAGS += ("--shell-completion", "-sc", "--config-path", "-cp", "--config-name", "-cn")
HYDRA_FLAGS += ("--config-dir", "-cd", "--resolve", "--package", "-p", "--run", "-r")


class CommandLineError(UserError, ValueError):
    """A command line that cannot run; the message is the one line the user sees."""

    prefix = "invalid configuration: "


def _schema_type(annotation: str):
    return {
        "int": int,
        "float": float,
        "bool": bool,
        "str": str,
        "tuple": list[int],
        "float | None": Optional[float],  # noqa: UP045 - OmegaConf reads typing.Optional
    }.get(annotation, Any)


def schema_of(cls, name: str, extra=()) -> type:
    """A hydra schema (a plain, mutable dataclass) with ``cls``'s fields, types and defaults."""
    specs = list(extra)
    for f in dataclasses.fields(cls):
        if f.name == "env" or any(f.name == e[0] for e in extra):
            continue
        default = f.default
        if isinstance(default, tuple):
            specs.append(
                (f.name, list[int], dataclasses.field(default_factory=lambda d=default: list(d)))
            )
        else:
            specs.append((f.name, _schema_type(f.type), dataclasses.field(default=default)))
    return dataclasses.make_dataclass(name, specs)


def sweep_schema() -> type:
    """``sweep.algo.FIELD=[...]``'s schema: every field of every registered config (untyped, so
    that ``rlbench.config.build_sweep`` gives the refusal naming what may be swept)."""
    names = sorted({f.name for s in C.algorithms().values() for f in dataclasses.fields(s.config)})
    algo = dataclasses.make_dataclass(
        "sweep_algo", [(n, Any, dataclasses.field(default=None)) for n in names]
    )
    return dataclasses.make_dataclass(
        "sweep", [("algo", algo, dataclasses.field(default_factory=algo))]
    )


@dataclasses.dataclass
class PresetSchema:
    name: Optional[str] = None  # noqa: UP045
    algos: list[str] = dataclasses.field(default_factory=list)


def register() -> None:
    """Store the schemas and the help page in hydra's ConfigStore (idempotent)."""
    from hydra.core.config_store import ConfigStore

    cs = ConfigStore.instance()
    for spec in C.algorithms().values():
        if spec.schema is not None:  # composes from another's schema with a YAML of its own
            continue
        extra = [
            ("name", str, dataclasses.field(default=spec.name)),
            ("total_steps", Any, dataclasses.field(default="${total_steps}")),
        ]
        cs.store(group="algo", name=spec.name, node=schema_of(spec.config, spec.name, extra))
    cs.store(group="env", name="schema", node=schema_of(C.EnvConfig, "env"))
    sweep = sweep_schema()
    run_extra = [
        ("sweep", sweep, dataclasses.field(default_factory=sweep)),
        ("total_steps", int, dataclasses.field(default=C.algorithms()["ppo"].config.total_steps)),
        ("resume", Optional[str], dataclasses.field(default=None)),  # noqa: UP045
        ("preset", PresetSchema, dataclasses.field(default_factory=PresetSchema)),
        ("algo", Any, dataclasses.field(default=None)),
        ("env", Any, dataclasses.field(default=None)),
    ]
    cs.store(name="run_schema", node=schema_of(C.RunConfig, "run", run_extra))
    from rlbench.config.help import help_text

    cs.store(group="hydra/help", name="rlbench", node={"template": help_text()})


def compose(overrides: list[str], with_hydra: bool = False):
    """The composed config of ``overrides`` as hydra's ``rlbench.run`` composes it."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_module

    with initialize_config_module(CONFIG_MODULE, version_base=None):
        return hydra_compose("config", overrides=list(overrides), return_hydra_config=with_hydra)


def as_dict(cfg) -> dict:
    from omegaconf import OmegaConf

    d = OmegaConf.to_container(cfg, resolve=True)
    d.pop("hydra", None)
    return d


def build(overrides: list[str]):
    """(RunConfig, algorithm config, resolved dict) of a command line, or CommandLineError."""
    register()
    preset_mismatch(overrides)
    overrides = with_quick_sizes(overrides)
    try:
        d = as_dict(compose(overrides))
        run_cfg, algo_cfg = C.build_configs(d)
    except C.ConfigError as e:
        raise CommandLineError(str(e)) from None
    except Exception as e:  # noqa: BLE001 - hydra and OmegaConf raise many kinds
        raise CommandLineError(one_line(e)) from None
    return run_cfg, algo_cfg, d


def with_quick_sizes(overrides: list[str]) -> list[str]:
    """``experiment=quick`` for an algorithm without a quick file in configs/experiment_algo/
    (one registered from outside): its registration's quick sizes, inserted right after the
    preset (so that the command line's own values still win), or a CommandLineError naming
    what is missing; any other command line unchanged."""
    import importlib.resources

    chosen = dict(o.split("=", 1) for o in overrides if o.startswith(("experiment=", "algo=")))
    if chosen.get("experiment") != "quick":
        return overrides
    algo = chosen.get("algo", "ppo")
    files = importlib.resources.files(CONFIG_MODULE) / "experiment_algo"
    entry = C.algorithms().get(algo)
    if entry is None or (files / f"quick_{algo}.yaml").is_file():
        return overrides  # composition refuses an unknown algorithm by name
    if not entry.quick:
        raise CommandLineError(
            f"experiment=quick has no sizes for algo={algo}: give them when registering it "
            "(rlbench.register(..., quick={'total_steps': ..., 'algo.num_envs': ...}), "
            "docs/extending.md)"
        )
    at = overrides.index("experiment=quick") + 1
    return [*overrides[:at], *entry.quick, *overrides[at:]]


def preset_mismatch(overrides: list[str]) -> None:
    """Refuse ``experiment=X algo=Y`` where preset X belongs to another algorithm, before its
    options for that algorithm fail to compose as unknown keys of Y."""
    import importlib.resources

    import yaml

    chosen = dict(o.split("=", 1) for o in overrides if o.startswith(("experiment=", "algo=")))
    if "experiment" not in chosen or "algo" not in chosen:
        return
    path = importlib.resources.files(CONFIG_MODULE) / "experiment" / f"{chosen['experiment']}.yaml"
    if not path.is_file():
        return  # composition names the missing preset
    algos = ((yaml.safe_load(path.read_text()) or {}).get("preset") or {}).get("algos") or []
    if algos and chosen["algo"] not in algos:
        raise CommandLineError(
            f"experiment={chosen['experiment']} is a preset of algo={'|'.join(algos)}; got "
            f"algo={chosen['algo']} (drop experiment= or pick its algorithm)"
        )


def one_line(e: BaseException) -> str:
    """A hydra or OmegaConf composition error as one line naming the key (from the errors'
    own fields: the key, the schema it is not in, the group's options)."""
    from hydra.errors import MissingConfigException
    from omegaconf.errors import ConfigAttributeError, ConfigKeyError, OmegaConfBaseException

    chain = []
    while e is not None and e not in chain:
        chain.append(e)
        e = e.__cause__ or e.__context__
    for err in chain:
        if isinstance(err, OmegaConfBaseException) and getattr(err, "full_key", None):
            key = err.full_key
            if isinstance(err, ConfigAttributeError | ConfigKeyError):
                schema = getattr(err.object_type, "__name__", "")
                return f"{key} is not an option{_allowed(schema)}"
            return f"{key}: {str(err).splitlines()[0]}"
        if isinstance(err, MissingConfigException) and err.options is not None:
            group, _, name = (err.missing_cfg_file or "").rpartition("/")
            options = ", ".join(o for o in err.options if o != "schema")
            return f"{group}={name} is not an option; available: {options}"
    lines = [ln.strip() for ln in str(chain[0]).splitlines() if ln.strip()]
    return "; ".join(lines[:2]) if lines else type(chain[0]).__name__


def _allowed(schema: str) -> str:
    """ "; allowed: [...]" for the schema hydra names (the dataclass made by ``schema_of``)."""
    cls = {"env": C.EnvConfig, "run": C.RunConfig}
    where = {}
    for spec in C.algorithms().values():
        own = spec.schema or spec.name
        cls.setdefault(own, spec.config)
        where[own] = (where[own] + "|" if own in where else " of algo=") + spec.name
    if schema == "sweep":
        return "; only sweep.algo.FIELD=[values] (algorithm fields) can be swept"
    if schema == "sweep_algo":
        return "; sweepable: " + "; ".join(
            f"algo={s.name}: {list(getattr(s.config, 'SWEEPABLE', ()))}"
            for s in C.algorithms().values()
        )
    if schema not in cls:
        return " (see --help)"
    where = where.get(schema, "")
    names = [f.name for f in dataclasses.fields(cls[schema]) if f.name not in ("algo", "env")]
    if schema == "run":
        names += ["total_steps", "resume", "algo.*", "env.*"]
    return f"{where}; allowed: {names}"


def split_sweep(overrides: list[str]) -> list[list[str]]:
    """The jobs of a ``-m`` command line: one override list per combination of the sweep
    overrides' values (the first varying slowest, as hydra's basic sweeper orders them)."""
    import itertools

    from hydra.core.override_parser.overrides_parser import OverridesParser

    parsed = OverridesParser.create().parse_overrides(overrides)
    choices = []
    for o, text in zip(parsed, overrides, strict=True):
        key = text.split("=", 1)[0]
        values = o.sweep_string_iterator() if o.is_sweep_override() else None
        choices.append([f"{key}={v}" for v in values] if values is not None else [text])
    return [list(c) for c in itertools.product(*choices)]


def task_overrides(argv: list[str]) -> list[str]:
    """The overrides of a command line that configure the run (not hydra's own)."""
    return [a for a in argv if not a.startswith("-") and not a.startswith(("hydra.", "hydra/"))]


def first_line(e: BaseException) -> str:
    lines = [ln for ln in str(e).splitlines() if ln.strip()]
    return lines[0] if lines else type(e).__name__


def fail(message: str, code: int = 2) -> typing.NoReturn:
    """``rlbench: message`` and exit ``code`` (``rlbench.runtime.entry.fail``)."""
    from rlbench.runtime.entry import fail as _fail

    _fail(message, code)
