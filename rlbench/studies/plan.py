"""What a study runs: its file (``configs/study/<name>.yaml`` or a path), the command line's
settings and overrides applied to the runs they fit, every run's configs checked before anything
is created."""

from __future__ import annotations

import dataclasses
import os

from rlbench.config import hydra as cli

STUDY_KEYS = (
    "study",
    "seeds",
    "out_dir",
    "resume",
    "episodes",
    "video_steps",
    "videos",
    "per_device",
    "robustness",
    "critical",
)
# how the run predicted to take longest (the study's critical path) keeps its alone speed under
# CUDA MPS: none (every run an equal client), priority (the others at below-normal MPS client
# priority), or threads:N (the others capped at N% of the card's SMs)
CRITICAL = ("none", "priority", "threads:N")


@dataclasses.dataclass
class Plan:
    """What a study runs: each run's label and overrides, and the study's own settings."""

    study: str
    seeds: int
    episodes: int
    video_steps: int | None
    videos: bool
    runs: dict  # label -> rlbench.run overrides
    # runs at once on each device: None lets the study choose (every run at once on a GPU under
    # CUDA MPS, one without it, one on a CPU); 2 on a 2-core CPU, where XLA compiles serially
    per_device: int | None = None
    # each run's final policies on perturbed bodies as well (rlbench.robustness), after training
    robustness: bool = False
    critical: str = "none"  # CRITICAL: the longest run's share of a GPU under MPS

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


def study_file(name: str) -> dict:
    """A study's runs: ``configs/study/<name>.yaml``, or a YAML file of the same form given by
    its path (a study of one's own)."""
    import importlib.resources

    import yaml

    if name.endswith((".yaml", ".yml")):
        if not os.path.isfile(name):
            raise cli.CommandLineError(f"study={name}: no such file")
        try:
            spec = yaml.safe_load(open(name)) or {}
        except yaml.YAMLError as e:
            raise cli.CommandLineError(
                f"study={name}: not valid YAML ({cli.first_line(e)})"
            ) from None
        if not isinstance(spec.get("runs"), dict) or not spec["runs"] or "seeds" not in spec:
            raise cli.CommandLineError(f"study={name}: needs seeds and a mapping of runs")
        return spec
    path = importlib.resources.files(cli.CONFIG_MODULE) / "study" / f"{name}.yaml"
    if not path.is_file():
        names = sorted(p.name[:-5] for p in path.parent.iterdir() if p.name.endswith(".yaml"))
        raise cli.CommandLineError(f"study={name} is not a study; available: {', '.join(names)}")
    return yaml.safe_load(path.read_text())


def parse(argv: list[str]) -> tuple[dict, list[str]]:
    """Split a command line into the study's own keys and the overrides of every run."""
    own, runs = {}, []
    for a in argv:
        key, _, value = a.partition("=")
        if key in STUDY_KEYS:
            own[key] = value
        elif a.startswith("-"):
            raise cli.CommandLineError(f"{a}: rlbench.study takes key=value arguments only")
        else:
            runs.append(a)
    for key in ("seeds", "episodes", "video_steps", "per_device"):
        if key in own and own[key] not in ("null", ""):
            if not own[key].replace("_", "").isdigit() or int(own[key]) < 1:
                raise cli.CommandLineError(f"{key} must be a positive integer; got {own[key]!r}")
    for key in ("videos", "robustness"):
        if own.get(key, "true") not in ("true", "false"):
            raise cli.CommandLineError(f"{key} must be true or false; got {own[key]!r}")
    if "critical" in own and not _critical_ok(own["critical"]):
        raise cli.CommandLineError(
            f"critical must be one of none, priority or threads:N (N a percentage 1-100); got "
            f"{own['critical']!r}"
        )
    if "out_dir" in own and not own["out_dir"].strip():
        raise cli.CommandLineError("out_dir must be a non-empty directory path; got ''")
    return own, runs


def make_plan(own: dict, extra: list[str]) -> Plan:
    """The study file with the command line's settings and overrides applied; every override
    goes to the runs it fits (``algo.updates_per_step`` to SAC runs only) and must fit one."""
    name = own.get("study", "paper")
    spec = study_file(name)
    name = os.path.splitext(os.path.basename(name))[0]
    seeds = int(own.get("seeds", spec["seeds"]))
    video_steps = _optional_int(own.get("video_steps", spec.get("video_steps")))
    runs, used = {}, set()
    for label, base in spec["runs"].items():
        overrides = [*base, f"seeds={seeds}"]
        try:
            options = _algo_options(overrides)
        except cli.CommandLineError as e:
            raise cli.CommandLineError(f"run {label}: {e}") from None
        for o in extra:
            if not fits(o, options):
                continue  # an option of another algorithm
            try:
                cli.build([*overrides, o])
            except cli.CommandLineError as e:
                raise cli.CommandLineError(f"run {label}: {e}") from None
            overrides.append(o)
            used.add(o)
        runs[label] = overrides
    unused = [o for o in extra if o not in used]
    if unused:
        raise cli.CommandLineError(f"{unused[0]} fits no run of study={name}")
    return Plan(
        name,
        seeds,
        int(own.get("episodes", spec.get("episodes", 10))),
        video_steps,
        own.get("videos", "true") == "true",
        runs,
        _optional_int(own.get("per_device", spec.get("per_device"))),
        str(own.get("robustness", spec.get("robustness", False))).lower() == "true",
        own.get("critical", spec.get("critical", "none")),
    )


def _critical_ok(value: str) -> bool:
    if value in ("none", "priority"):
        return True
    head, _, n = value.partition(":")
    return head == "threads" and n.isdigit() and 1 <= int(n) <= 100


def _algo_options(overrides: list[str]) -> set[str]:
    """The option names of the algorithm a run's overrides choose (its config record's fields)."""
    import dataclasses

    from rlbench.config import algorithms

    run_cfg, _, _ = cli.build(overrides)
    return {f.name for f in dataclasses.fields(algorithms()[run_cfg.algo].config)}


def fits(override: str, options: set[str]) -> bool:
    """Whether a command-line override applies to a run whose algorithm has ``options``: an
    ``algo.X`` or ``sweep.algo.X`` where X is one of them; every other key applies to all runs."""
    key = override.split("=", 1)[0].lstrip("+~")
    for prefix in ("algo.", "sweep.algo."):
        if key.startswith(prefix):
            return key[len(prefix) :].split(".")[0] in options
    return True


def _optional_int(value) -> int | None:
    return None if value in (None, "null", "") else int(value)


def check(plan: Plan) -> dict:
    """Every run's configs, built before anything is created; one line for the first bad one."""
    built = {}
    for label, overrides in plan.runs.items():
        try:
            built[label] = cli.build(overrides)[:2]
        except cli.CommandLineError as e:
            raise cli.CommandLineError(f"run {label}: {e}") from None
    settings = {(r.deterministic, r.matmul_precision) for r, _ in built.values()}
    if len(settings) > 1:
        raise cli.CommandLineError(
            "every run of a study needs the same deterministic and matmul_precision"
        )
    return built
