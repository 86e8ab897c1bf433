"""Typed, frozen configuration records, their checks, and the table of algorithms.

The dataclasses are the one source of defaults: hydra's schema (``rlbench.cli``) and the
generated ``--help`` are made from their fields and each field's help line (``option``). Every
check names its field and what is allowed, and runs when a record is built, before anything is
traced.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

from rlbench.checks import (  # noqa: F401 - ConfigError and require are this module's API too
    ConfigError,
    _at_least_zero,
    _check_types,
    _is_int,
    _one_of,
    _positive,
    _steps,
    _unit,
    _widths,
    require,
)


def option(default, help: str):
    """A config field with its default and the one line ``--help`` prints beside it (the
    field's ``metadata["help"]``); for a record of a user's own algorithm too."""
    return field(default=default, metadata={"help": help})


ACTIVATION_NAMES = ("relu", "tanh", "elu", "silu")
MATMUL_PRECISIONS = ("highest", "high", "default")
MAX_EPISODE_LENGTH = 1_000_000


@dataclass(frozen=True)
class EnvConfig:
    """Which task, which model, and how long an episode may last."""

    PREFIX = "env."
    name: str = option("hopper", "hopper | halfcheetah | walker2d | ant | pointmass (a test probe)")
    model: str = option("gymnasium", "gymnasium (its v4 model files) | brax (Brax's ports)")
    episode_length: int = option(1000, "time limit in steps (Gymnasium v4: 1000)")
    solver_iterations: int = option(0, "constraint-solver iterations; 0 keeps the model file's")
    ls_iterations: int = option(0, "solver line-search iterations; 0 keeps the model file's")

    def __post_init__(self):
        from rlbench.envs import ENV_NAMES, MODELS

        _check_types(self)
        _one_of(self, "name", ENV_NAMES)
        _one_of(self, "model", MODELS)
        _positive(self, "episode_length")
        require(
            self.episode_length <= MAX_EPISODE_LENGTH,
            "env.episode_length",
            f"<= {MAX_EPISODE_LENGTH:,}",
            self.episode_length,
        )
        _at_least_zero(self, "solver_iterations", "ls_iterations")


@dataclass(frozen=True)
class PPOConfig:
    """PPO. variant 'gae': GAE(lambda) with minibatches and epochs; 'base': returns-to-go minus the
    value baseline, as the study's base PPO."""

    PREFIX = "algo."
    # fields whose values can be a batch axis beside the seeds (sweep.algo.FIELD=[...]): they
    # change no array shape and no branch of the program
    SWEEPABLE = ("learning_rate", "gamma", "gae_lambda", "clip_eps", "vf_coef", "ent_coef")
    SWEEPABLE += ("init_std", "reward_scale")
    variant: str = option("gae", "gae | base (returns-to-go minus the value baseline)")
    total_steps: int = option(1_000_000, "environment steps per seed")
    num_envs: int = option(1, "parallel environments per seed (the study stepped one)")
    rollout_steps: int = option(2048, "steps per environment per iteration")
    num_epochs: int = option(10, "passes over each rollout")
    num_minibatches: int = option(32, "minibatches per epoch (study: minibatch = rollout / 32)")
    learning_rate: float = option(3e-4, "Adam step size")
    anneal_lr: bool = option(False, "decay the learning rate linearly to 0 over training")
    gamma: float = option(0.99, "discount")
    gae_lambda: float = option(0.95, "GAE lambda (unused by the base variant)")
    clip_eps: float = option(0.2, "surrogate clip range")
    vf_coef: float = option(0.5, "value-loss weight c1")
    ent_coef: float = option(0.01, "entropy bonus weight c2")
    max_grad_norm: float = option(
        0.0, "global-norm gradient clip; 0 disables (the study names none)"
    )
    normalize_advantages: bool = option(
        True, "advantages to mean 0, std 1 (over advantage_norm_over)"
    )
    advantage_norm_over: str = option(
        "minibatch", "minibatch (the study's PPO) | batch (each rollout)"
    )
    # start each environment's first episode at a random step of its time limit, so that the
    # parallel environments' episodes end at different times instead of all at once
    stagger_starts: bool = option(False, "first episodes start at random steps of the time limit")
    learn_std: bool = option(
        False, "false: fixed action std init_std (study); true: learned log-std"
    )
    init_std: float = option(0.5, "action std (initial, if learned)")
    actor_hidden: tuple = option((64, 64), "actor hidden layer widths")
    critic_hidden: tuple = option((64, 64), "critic hidden layer widths")
    activation: str = option("relu", "relu | tanh | elu | silu")
    normalize_obs: bool = option(False, "running mean/var observation normalisation")
    normalize_reward: bool = option(
        False, "rewards / running std of the discounted return, clip +-10"
    )
    reward_scale: float = option(1.0, "multiplies the learner's rewards (returns are reported raw)")
    eval_every: int = option(10, "iterations between deterministic evaluations")
    eval_episodes: int = option(5, "episodes per evaluation")

    def __post_init__(self):
        _check_types(self)
        _one_of(self, "variant", ("gae", "base"))
        _one_of(self, "advantage_norm_over", ("minibatch", "batch"))
        _positive(self, "total_steps", "num_envs", "rollout_steps", "num_epochs", "num_minibatches")
        _positive(self, "learning_rate", "clip_eps", "init_std", "eval_every", "eval_episodes")
        _positive(self, "reward_scale")
        _unit(self, "gamma", "gae_lambda")
        _at_least_zero(self, "vf_coef", "ent_coef", "max_grad_norm")
        _one_of(self, "activation", ACTIVATION_NAMES)
        _widths(self, "actor_hidden", "critic_hidden")
        require(
            self.batch_size % self.num_minibatches == 0,
            "algo.num_minibatches",
            f"a divisor of the batch num_envs * rollout_steps = {self.batch_size}",
            self.num_minibatches,
        )
        require(
            self.total_steps >= self.batch_size,
            "algo.total_steps",
            f">= one batch (num_envs * rollout_steps = {self.batch_size})",
            self.total_steps,
        )
        _steps(self, self.batch_size)

    @property
    def batch_size(self) -> int:
        return self.num_envs * self.rollout_steps

    @property
    def minibatch_size(self) -> int:
        return self.batch_size // self.num_minibatches

    @property
    def num_iterations(self) -> int:
        return self.total_steps // self.batch_size

    @property
    def steps_per_iteration(self) -> int:
        return self.batch_size


class OffPolicySchedule:
    """The iteration arithmetic of a replay-buffer learner's record, for a record with
    ``total_steps``, ``num_envs``, ``log_every`` (environment steps per seed per logged
    iteration), ``warmup_steps`` and ``buffer_size`` fields (SAC's; TD3's in examples/)."""

    @property
    def env_steps_per_iter_per_env(self) -> int:
        """Vectorised environment steps per logged iteration."""
        return self.log_every // self.num_envs

    @property
    def warmup_iterations(self) -> int:
        return self.warmup_steps // self.log_every

    @property
    def num_iterations(self) -> int:
        return self.total_steps // self.log_every

    @property
    def steps_per_iteration(self) -> int:
        return self.log_every

    @property
    def capacity_rows(self) -> int:
        """Buffer rows: each row holds one transition of every environment of a seed."""
        return max(1, -(-self.buffer_size // self.num_envs))


@dataclass(frozen=True)
class SACConfig(OffPolicySchedule):
    """SAC with twin critics, Polyak-averaged targets and automatic temperature."""

    PREFIX = "algo."
    # fields whose values can be a batch axis beside the seeds (sweep.algo.FIELD=[...])
    SWEEPABLE = ("learning_rate", "alpha_learning_rate", "gamma", "tau", "init_alpha")
    SWEEPABLE += ("target_entropy", "reward_scale")
    total_steps: int = option(1_000_000, "environment steps per seed")
    num_envs: int = option(1, "parallel environments per seed (the study stepped one)")
    learning_rate: float = option(
        3e-4, "Adam step size of actor, critics and (by default) temperature"
    )
    alpha_learning_rate: float | None = option(
        None, "the temperature's own step size; null: learning_rate"
    )
    gamma: float = option(0.99, "discount")
    tau: float = option(0.005, "Polyak factor of the target critics")
    batch_size: int = option(256, "transitions per gradient update")
    buffer_size: int = option(1_000_000, "replay buffer transitions per seed")
    warmup_steps: int = option(
        5_000, "uniform random actions first (the study names none; CleanRL: 5000)"
    )
    updates_per_step: int = option(
        1, "gradient updates per vectorised step of all num_envs environments"
    )
    # n-step returns: the critics' target sums up to n rewards (fewer where the episode ends) and
    # bootstraps gamma**n from the n-th next state, which many parallel environments and few
    # updates per sample favour (FastTD3, Seo et al. 2025); 1 is SAC's one-step target
    n_step: int = option(1, "rewards summed in the critics' target before bootstrapping")
    block_sampling: bool = option(False, "draw a step's minibatches and noise at once (one gather)")
    update_unroll: int = option(
        1, "updates per iteration of the compiled update loop (scan unroll)"
    )
    actor_hidden: tuple = option(
        (256, 256), "actor hidden widths (the study names none; SAC's usual)"
    )
    critic_hidden: tuple = option((256, 256), "critic hidden widths")
    # layer normalisation of each critic hidden layer: keeps Q from growing without bound at
    # high update-to-data ratios (RLPD, Ball et al. 2023); off in the study's SAC
    critic_layer_norm: bool = option(False, "layer normalisation in each critic hidden layer")
    activation: str = option("relu", "relu | tanh | elu | silu")
    init_alpha: float = option(1.0, "initial temperature")
    autotune_alpha: bool = option(True, "learn the temperature toward target_entropy")
    target_entropy: float | None = option(None, "null: minus the action dimension")
    max_grad_norm: float = option(0.0, "global-norm gradient clip; 0 disables")
    reward_scale: float = option(1.0, "multiplies the learner's rewards (returns are reported raw)")
    # standardising observations by running statistics puts every body's inputs on one scale,
    # which every massively parallel SAC/TD3 recipe does (FastTD3, PQL, Brax); off in the study
    normalize_obs: bool = option(
        False, "running mean/var observation normalisation (actor and critics; in policy.msgpack)"
    )
    modified_reward: bool = option(False, "the study's shaping: +1 if the torso z >= 0, else -2")
    log_every: int = option(
        1000, 'environment steps per seed between rows of metrics ("an iteration")'
    )
    eval_every: int = option(10, "iterations between deterministic evaluations")
    eval_episodes: int = option(5, "episodes per evaluation")

    def __post_init__(self):
        _check_types(self)
        _positive(self, "total_steps", "num_envs", "learning_rate", "batch_size", "buffer_size")
        _positive(self, "updates_per_step", "update_unroll", "init_alpha", "log_every", "n_step")
        _positive(self, "eval_every")
        _positive(self, "eval_episodes", "reward_scale")
        _unit(self, "gamma", "tau")
        _at_least_zero(self, "warmup_steps", "max_grad_norm")
        if self.alpha_learning_rate is not None:
            _positive(self, "alpha_learning_rate")
        _one_of(self, "activation", ACTIVATION_NAMES)
        _widths(self, "actor_hidden", "critic_hidden")
        require(
            self.log_every % self.num_envs == 0,
            "algo.log_every",
            f"a multiple of algo.num_envs = {self.num_envs}",
            self.log_every,
        )
        require(
            self.total_steps >= self.log_every,
            "algo.total_steps",
            f">= algo.log_every = {self.log_every}",
            self.total_steps,
        )
        require(
            self.warmup_steps % self.log_every == 0,
            "algo.warmup_steps",
            f"a multiple of algo.log_every = {self.log_every}",
            self.warmup_steps,
        )
        require(
            self.warmup_iterations < self.num_iterations,
            "algo.warmup_steps",
            f"below the steps trained, algo.total_steps = {self.total_steps} (else no "
            "gradient update is made)",
            self.warmup_steps,
        )
        require(
            self.buffer_size >= self.batch_size,
            "algo.buffer_size",
            f">= algo.batch_size = {self.batch_size}",
            self.buffer_size,
        )
        most = min(self.capacity_rows, max(1, self.warmup_steps // self.num_envs))
        require(
            self.n_step <= most,
            "algo.n_step",
            f"at most {most}: the warm-up's vectorised steps (algo.warmup_steps / algo.num_envs) "
            "and the buffer's rows, so that n rows are written before the first update",
            self.n_step,
        )
        _steps(self, self.log_every)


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
    """Import, once, what registers algorithms from outside rlbench: the modules named in
    RLBENCH_ALGORITHMS (child processes inherit it) and the entry points of group
    rlbench.algorithms (an entry point may name a module or a function to call)."""
    global _plugins_loaded
    if _plugins_loaded:
        return
    _plugins_loaded = True
    import importlib
    import importlib.metadata
    import os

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


register("ppo", PPOConfig, "rlbench.algos.ppo", fixed=(("variant", "gae"),), label="PPO (GAE)")
register(
    "ppo_base",
    PPOConfig,
    "rlbench.algos.ppo",
    fixed=(("variant", "base"),),
    schema="ppo",
    label="base PPO",
)
register("sac", SACConfig, "rlbench.algos.sac", label="SAC", sizes=("num_envs", "buffer_size"))


@dataclass(frozen=True)
class Sweep:
    """Hyperparameter values as a batch axis beside the seeds (``sweep.algo.FIELD=[v1,v2,...]``):
    a trial for every combination of the swept values (a grid, the first field varying slowest)
    and every seed, all in the run's one program. No sweep: one combination, the config's own."""

    fields: tuple = option((), "swept algo fields, in command-line order")
    values: tuple = option((), "per field, its values")

    @property
    def combinations(self) -> list[dict]:
        import itertools

        return [dict(zip(self.fields, c, strict=True)) for c in itertools.product(*self.values)]

    @property
    def size(self) -> int:
        import math

        return math.prod(len(v) for v in self.values)

    def as_dict(self) -> dict:
        """As config.yaml keeps it: ``{"algo": {FIELD: [values]}}``, {} without a sweep."""
        return (
            {"algo": {f: list(v) for f, v in zip(self.fields, self.values, strict=True)}}
            if self.fields
            else {}
        )


def build_sweep(d, spec: Algorithm, algo: dict) -> Sweep:
    """A composed config's ``sweep`` (``{"algo": {FIELD: [values]}}`` or empty) -> Sweep, or a
    ConfigError naming the field: only the algorithm's ``SWEEPABLE`` fields, each a non-empty list
    of distinct numbers every one of which the config's own checks accept."""
    if not d:
        return Sweep()
    require(isinstance(d, dict), "sweep", "sweep.algo.FIELD=[values]", d)
    for key in d:
        require(key == "algo", f"sweep.{key}", "absent: only algo.* fields can be swept", d[key])
    swept = {k: v for k, v in (d.get("algo") or {}).items() if v is not None}
    sweepable = list(getattr(spec.config, "SWEEPABLE", ()))
    fields_, values = [], []
    for name, vals in swept.items():
        where = f"sweep.algo.{name}"
        if name not in {f.name for f in fields(spec.config)}:
            raise ConfigError(
                f"{where} is not an option of algo={spec.name}; sweepable: {sweepable}"
            )
        if name not in sweepable:
            raise ConfigError(
                f"{where}: {name} shapes the program (array sizes or its branches), so its values "
                f"cannot share one; sweepable for algo={spec.name}: {sweepable} (for {name}, one "
                f"run per value: -m algo.{name}=A,B)"
            )
        ok = isinstance(vals, list | tuple) and len(vals) > 0
        ok = ok and all(isinstance(v, int | float) and not isinstance(v, bool) for v in vals)
        require(ok, where, "a non-empty list of numbers, e.g. [1e-4,3e-4]", vals)
        twice = sorted({v for v in vals if list(vals).count(v) > 1})
        require(not twice, where, f"a list of distinct values ({twice} appear twice)", list(vals))
        for v in vals:
            try:
                spec.config(**{**algo, name: float(v)})
            except ConfigError as e:
                raise ConfigError(f"{where}={v}: {e}") from None
        fields_.append(name)
        values.append(tuple(float(v) for v in vals))
    return Sweep(tuple(fields_), tuple(values))


@dataclass(frozen=True)
class RunConfig:
    """What one run does besides its algorithm: seeds, devices, chunks, checkpoints."""

    PREFIX = ""
    algo: str = option("ppo", "the algorithm: a registered name (Groups above)")
    seeds: int = option(5, "independent trials, all in one batched program")
    seed: int = option(0, "base key; trial i uses fold_in(PRNGKey(seed), i)")
    chunk_iterations: int = option(
        0, "iterations per compiled chunk between progress lines; 0: automatic"
    )
    checkpoint_every: int = option(1, "chunks between checkpoints; 0: only at the end")
    out_dir: str = option("runs", "where new run directories go")
    devices: str | int = option("all", "devices the seed axis is split over: all, or a count")
    matmul_precision: str = option("highest", "highest | high | default (TF32 on GPUs hurts RL)")
    deterministic: bool = option(False, "XLA's deterministic GPU kernels (bit-identical reruns)")
    env: EnvConfig = field(default_factory=EnvConfig, metadata={"help": "env.*, below"})
    sweep: Sweep = field(default_factory=Sweep, metadata={"help": "sweep.algo.FIELD=[...]"})

    @property
    def trials(self) -> int:
        """The batch of one program: every seed for every combination of swept values."""
        return self.seeds * self.sweep.size

    def __post_init__(self):
        _one_of(self, "algo", algo_names())
        _check_types(self)
        _positive(self, "seeds")
        _at_least_zero(self, "chunk_iterations", "checkpoint_every")
        require(0 <= self.seed < 2**32, "seed", "an integer in [0, 2**32)", self.seed)
        require(self.out_dir.strip() != "", "out_dir", "a non-empty directory path", self.out_dir)
        require(
            self.devices == "all" or (_is_int(self.devices) and self.devices > 0),
            "devices",
            "'all' or a positive integer",
            self.devices,
        )
        _one_of(self, "matmul_precision", MATMUL_PRECISIONS)


RUN_KEYS = tuple(f.name for f in fields(RunConfig) if f.name not in ("algo", "env", "sweep"))


def build_configs(d: dict) -> tuple[RunConfig, PPOConfig | SACConfig]:
    """A resolved config dict (``config.yaml`` or hydra's) -> (RunConfig, algorithm config).
    Keys hydra adds that are not part of a run (``resume``, ``preset``, ``total_steps``) are
    ignored. Raises ConfigError naming the field and what is allowed."""
    d = dict(d)
    algo = dict(d.pop("algo", None) or {})
    name = algo.pop("name", None)
    require(name in algorithms(), "algo", f"one of {list(algo_names())}", name)
    spec = ALGORITHMS[name]
    _known(algo, spec.config, f"algo.{{}} is not an option of algo={name}")
    for key, want in spec.fixed:
        require(algo.get(key, want) == want, f"algo.{key}", f"{want!r} for algo={name}", algo[key])
        algo[key] = want
    env = dict(d.pop("env", None) or {})
    _known(env, EnvConfig, "env.{} is not an option")
    preset = d.get("preset") or {}
    if preset.get("name") and preset.get("algos") and name not in preset["algos"]:
        raise ConfigError(
            f"experiment={preset['name']} is a preset of algo={'|'.join(preset['algos'])}; got "
            f"algo={name} (drop experiment= or pick its algorithm)"
        )
    algo_cfg = spec.config(**algo)
    swept = build_sweep(d.get("sweep"), spec, algo)
    run = RunConfig(
        algo=name, env=EnvConfig(**env), sweep=swept, **{k: d[k] for k in RUN_KEYS if k in d}
    )
    return run, algo_cfg


def _known(d: dict, cls, message: str) -> None:
    allowed = [f.name for f in fields(cls)]
    for key in d:
        if key not in allowed:
            raise ConfigError(message.format(key) + f"; allowed: {allowed}")


def config_dict(run_cfg: RunConfig, algo_cfg) -> dict:
    """The resolved configuration as plain data (a run directory's ``config.yaml``)."""
    import dataclasses

    def plain(x):
        return {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(x).items()}

    out = {
        "algo": {"name": run_cfg.algo, **plain(algo_cfg)},
        "env": plain(run_cfg.env),
        **{k: getattr(run_cfg, k) for k in RUN_KEYS},
    }
    if run_cfg.sweep.fields:  # a plain run's config.yaml (and its checkpoint's) is unchanged
        out["sweep"] = run_cfg.sweep.as_dict()
    return out
