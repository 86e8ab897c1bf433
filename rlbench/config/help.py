"""``python -m rlbench.run --help``: every option of every record with its default and help line
(``rlbench.config.option``), the groups, the presets in configs/experiment/ and the run-level
keys hydra adds, generated from the records themselves."""

from __future__ import annotations

import dataclasses

from rlbench import config as C
from rlbench.config.fields import CONFIG_MODULE


def field_help(cls) -> dict[str, str]:
    """Each field's help line (``rlbench.config.option``): what ``--help`` prints beside it."""
    return {f.name: f.metadata.get("help", "") for f in dataclasses.fields(cls)}


RUN_EXTRA_HELP = {
    "sweep.algo.FIELD": "[v1,v2,...]: values as a batch axis beside the seeds, one program "
    "(several fields: a grid; the fields each algorithm can sweep are its SWEEPABLE)",
    "total_steps": "environment steps per trial (sets algo.total_steps)",
    "resume": "a run directory to continue from its checkpoint (total_steps= may extend it)",
}


def _options(cls, prefix: str, skip=()) -> list[str]:
    helps = field_help(cls)
    lines = []
    for f in dataclasses.fields(cls):
        if f.name in skip or f.name == "env":
            continue
        default = list(f.default) if isinstance(f.default, tuple) else f.default
        default = (
            "null"
            if default is None
            else str(default).lower()
            if isinstance(default, bool)
            else default
        )
        lines.append(f"  {prefix}{f.name}={default}".ljust(34) + "  " + helps.get(f.name, ""))
    return lines


def _algorithm_options() -> list[str]:
    """One section per config record of the registry, naming the algorithms that use it."""
    by_config: dict[type, list] = {}
    for spec in C.algorithms().values():
        by_config.setdefault(spec.config, []).append(spec)
    lines = []
    for cls, specs in by_config.items():
        names = ", ".join(
            f"algo={s.name}" + (": " + ", ".join(f"{k}={v}" for k, v in s.fixed) if s.fixed else "")
            for s in specs
        )
        title = " ".join((cls.__doc__ or cls.__name__).split()).split(". ")[0].rstrip(".")
        lines += [f"{title} ({names}):", *_options(cls, "algo."), ""]
    return lines


def preset_patterns(env_names) -> list[str]:
    """The presets in configs/experiment/, each environment's copies of one preset as one
    ``<name>_<env>`` entry: paper_sac_<env>, quick, ..."""
    import importlib.resources

    folder = importlib.resources.files(CONFIG_MODULE) / "experiment"
    stems = sorted(f.name[: -len(".yaml")] for f in folder.iterdir() if f.name.endswith(".yaml"))
    out = []
    for stem in stems:
        env = next((e for e in env_names if stem.endswith("_" + e)), None)
        name = stem if env is None else stem[: -len(env)] + "<env>"
        if name not in out:
            out.append(name)
    return out


def help_text() -> str:
    from rlbench.envs import ENV_NAMES

    lines = [
        "rlbench: PPO and SAC on MJX locomotion, every seed in one XLA program",
        "",
        "python -m rlbench.run [algo=...] [env=...] [experiment=PRESET] [key=value ...]",
        "python -m rlbench.run -m algo=ppo,sac env=hopper,halfcheetah     (one run each)",
        "python -m rlbench.run algo=sac sweep.algo.learning_rate=[1e-4,3e-4]  (one program)",
        "",
        "Groups:",
        f"  algo        {' | '.join(C.algo_names())}",
        f"  env         {' | '.join(ENV_NAMES)}",
        f"  experiment  {' | '.join(preset_patterns(ENV_NAMES))}",
        "",
        "Run options:",
        *_options(C.RunConfig, "", skip=("algo", "sweep")),
        *[f"  {k}=...".ljust(34) + "  " + v for k, v in RUN_EXTRA_HELP.items()],
        "",
        "Environment options (env.*):",
        *_options(C.EnvConfig, "env."),
        "",
        *_algorithm_options(),
        "This configuration:",
        "",
        "$CONFIG",
    ]
    return "\n".join(lines)


# -- composing and checking command lines ----------------------------------------------------------
