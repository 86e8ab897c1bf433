"""Typed, frozen configuration records, their checks, and the table of algorithms.

The dataclasses are the one source of defaults: hydra's schema (``rlbench.cli``) and the
generated ``--help`` are made from their fields and the comment beside each. Every check names
its field and what is allowed, and runs when a record is built, before anything is traced.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

ACTIVATION_NAMES = ("relu", "tanh", "elu", "silu")
MATMUL_PRECISIONS = ("highest", "high", "default")
MAX_STEPS = 2**31 - 1  # environment steps per seed: the counters in the jitted state are int32
MAX_ITERATIONS = 1_000_000  # logged iterations per seed: rows of metrics.csv per seed
MAX_EPISODE_LENGTH = 1_000_000


class ConfigError(ValueError):
    """A configuration value outside what is allowed."""


def require(ok: bool, name: str, allowed: str, value) -> None:
    if not ok:
        raise ConfigError(f"{name} must be {allowed}; got {value!r}")


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _check_types(obj) -> None:
    """Reject values of the wrong type and non-finite numbers; the type is the field's annotation
    (a string: this module uses postponed annotations)."""
    for f in fields(obj):
        value, kind = getattr(obj, f.name), f.type
        name = f"{obj.PREFIX}{f.name}"
        if kind == "bool":
            require(isinstance(value, bool), name, "true or false", value)
        elif kind == "int":
            require(_is_int(value), name, "an integer", value)
        elif kind in ("float", "float | None"):
            if value is None and kind == "float | None":
                continue
            require(_is_number(value), name, "a number" + (" or null" * (kind != "float")), value)
            require(math.isfinite(value), name, "a finite number", value)
        elif kind == "str":
            require(isinstance(value, str), name, "a string", value)


def _positive(obj, *names: str) -> None:
    for n in names:
        require(getattr(obj, n) > 0, f"{obj.PREFIX}{n}", "> 0", getattr(obj, n))


def _at_least_zero(obj, *names: str) -> None:
    for n in names:
        require(getattr(obj, n) >= 0, f"{obj.PREFIX}{n}", ">= 0", getattr(obj, n))


def _unit(obj, *names: str) -> None:
    for n in names:
        v = getattr(obj, n)
        require(0.0 <= v <= 1.0, f"{obj.PREFIX}{n}", "in [0, 1]", v)


def _one_of(obj, name: str, allowed) -> None:
    v = getattr(obj, name)
    require(v in allowed, f"{obj.PREFIX}{name}", f"one of {list(allowed)}", v)


def _widths(obj, *names: str) -> None:
    for n in names:
        v = getattr(obj, n)
        ok = isinstance(v, tuple | list) and len(v) > 0 and all(_is_int(w) and w > 0 for w in v)
        require(ok, f"{obj.PREFIX}{n}", "a non-empty list of positive layer widths", v)
        object.__setattr__(obj, n, tuple(v))


def _steps(obj, per_iteration: int) -> None:
    """total_steps within the int32 counters and at most MAX_ITERATIONS logged iterations."""
    p = obj.PREFIX
    require(obj.total_steps <= MAX_STEPS, f"{p}total_steps", f"<= {MAX_STEPS:,}", obj.total_steps)
    require(
        obj.total_steps // per_iteration <= MAX_ITERATIONS,
        f"{p}total_steps",
        f"at most {MAX_ITERATIONS:,} iterations of {per_iteration:,} steps",
        obj.total_steps,
    )


@dataclass(frozen=True)
class EnvConfig:
    """Which task, which model, and how long an episode may last."""

    PREFIX = "env."
    name: str = "hopper"  # hopper | halfcheetah | pointmass (a probe task for tests)
    model: str = "gymnasium"  # gymnasium (its v4 model files) | brax (Brax's ports)
    episode_length: int = 1000  # time limit in steps (Gymnasium v4: 1000)
    solver_iterations: int = 0  # constraint-solver iterations; 0 keeps the model file's
    ls_iterations: int = 0  # solver line-search iterations; 0 keeps the model file's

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
    variant: str = "gae"  # gae | base (returns-to-go minus the value baseline)
    total_steps: int = 1_000_000  # environment steps per seed
    num_envs: int = 1  # parallel environments per seed (the study stepped one)
    rollout_steps: int = 2048  # steps per environment per iteration
    num_epochs: int = 10  # passes over each rollout
    num_minibatches: int = 32  # minibatches per epoch (study: minibatch = rollout / 32)
    learning_rate: float = 3e-4  # Adam step size
    anneal_lr: bool = False  # decay the learning rate linearly to 0 over training
    gamma: float = 0.99  # discount
    gae_lambda: float = 0.95  # GAE lambda (unused by the base variant)
    clip_eps: float = 0.2  # surrogate clip range
    vf_coef: float = 0.5  # value-loss weight c1
    ent_coef: float = 0.01  # entropy bonus weight c2
    max_grad_norm: float = 0.0  # global-norm gradient clip; 0 disables (the study names none)
    normalize_advantages: bool = True  # per minibatch
    learn_std: bool = False  # false: fixed action std init_std (study); true: learned log-std
    init_std: float = 0.5  # action std (initial, if learned)
    actor_hidden: tuple = (64, 64)  # actor hidden layer widths
    critic_hidden: tuple = (64, 64)  # critic hidden layer widths
    activation: str = "relu"  # relu | tanh | elu | silu
    normalize_obs: bool = False  # running mean/var observation normalisation
    normalize_reward: bool = False  # rewards / running std of the discounted return, clip +-10
    reward_scale: float = 1.0  # multiplies the learner's rewards (returns are reported raw)
    eval_every: int = 10  # iterations between deterministic evaluations
    eval_episodes: int = 5  # episodes per evaluation

    def __post_init__(self):
        _check_types(self)
        _one_of(self, "variant", ("gae", "base"))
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


@dataclass(frozen=True)
class SACConfig:
    """SAC with twin critics, Polyak-averaged targets and automatic temperature."""

    PREFIX = "algo."
    total_steps: int = 1_000_000  # environment steps per seed
    num_envs: int = 1  # parallel environments per seed (the study stepped one)
    learning_rate: float = 3e-4  # Adam step size of actor, critics and (by default) temperature
    alpha_learning_rate: float | None = None  # the temperature's own step size; null: learning_rate
    gamma: float = 0.99  # discount
    tau: float = 0.005  # Polyak factor of the target critics
    batch_size: int = 256  # transitions per gradient update
    buffer_size: int = 1_000_000  # replay buffer transitions per seed
    warmup_steps: int = 5_000  # uniform random actions first (the study names none; CleanRL: 5000)
    updates_per_step: int = 1  # gradient updates per vectorised step of all num_envs environments
    block_sampling: bool = False  # draw a step's minibatches and noise at once (one gather)
    update_unroll: int = 1  # updates per iteration of the compiled update loop (scan unroll)
    actor_hidden: tuple = (256, 256)  # actor hidden widths (the study names none; SAC's usual)
    critic_hidden: tuple = (256, 256)  # critic hidden widths
    activation: str = "relu"  # relu | tanh | elu | silu
    init_alpha: float = 1.0  # initial temperature
    autotune_alpha: bool = True  # learn the temperature toward target_entropy
    target_entropy: float | None = None  # null: minus the action dimension
    max_grad_norm: float = 0.0  # global-norm gradient clip; 0 disables
    reward_scale: float = 1.0  # multiplies the learner's rewards (returns are reported raw)
    modified_reward: bool = False  # the study's shaping: +1 if the torso z >= 0, else -2
    log_every: int = 1000  # environment steps per seed between rows of metrics ("an iteration")
    eval_every: int = 10  # iterations between deterministic evaluations
    eval_episodes: int = 5  # episodes per evaluation

    def __post_init__(self):
        _check_types(self)
        _positive(self, "total_steps", "num_envs", "learning_rate", "batch_size", "buffer_size")
        _positive(self, "updates_per_step", "update_unroll", "init_alpha", "log_every")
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
        _steps(self, self.log_every)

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
class Algorithm:
    """One entry of the table of algorithms: its command-line name, its config record, the module
    that implements it (imported when first used), and the values its name fixes."""

    name: str
    config: type
    module: str
    fixed: tuple = ()  # (field, value) pairs the name implies, e.g. PPO's variant

    def load(self):
        import importlib

        return importlib.import_module(self.module)


ALGORITHMS = {
    "ppo": Algorithm("ppo", PPOConfig, "rlbench.algos.ppo", (("variant", "gae"),)),
    "ppo_base": Algorithm("ppo_base", PPOConfig, "rlbench.algos.ppo", (("variant", "base"),)),
    "sac": Algorithm("sac", SACConfig, "rlbench.algos.sac"),
}
ALGOS = tuple(ALGORITHMS)


@dataclass(frozen=True)
class RunConfig:
    """What one run does besides its algorithm: seeds, devices, chunks, checkpoints."""

    PREFIX = ""
    algo: str = "ppo"  # ppo (GAE, minibatches) | ppo_base (the study's base PPO) | sac
    seeds: int = 5  # independent trials, all in one batched program
    seed: int = 0  # base key; trial i uses fold_in(PRNGKey(seed), i)
    chunk_iterations: int = 0  # iterations per compiled chunk between progress lines; 0: automatic
    checkpoint_every: int = 1  # chunks between checkpoints; 0: only at the end
    out_dir: str = "runs"  # where new run directories go
    devices: str | int = "all"  # devices the seed axis is split over: all, or a count
    matmul_precision: str = "highest"  # highest | high | default (TF32 on GPUs hurts RL)
    deterministic: bool = False  # XLA's deterministic GPU kernels (bit-identical reruns)
    env: EnvConfig = field(default_factory=EnvConfig)

    def __post_init__(self):
        _one_of(self, "algo", ALGOS)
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


RUN_KEYS = tuple(f.name for f in fields(RunConfig) if f.name not in ("algo", "env"))


def build_configs(d: dict) -> tuple[RunConfig, PPOConfig | SACConfig]:
    """A resolved config dict (``config.yaml`` or hydra's) -> (RunConfig, algorithm config).
    Keys hydra adds that are not part of a run (``resume``, ``preset``, ``total_steps``) are
    ignored. Raises ConfigError naming the field and what is allowed."""
    d = dict(d)
    algo = dict(d.pop("algo", None) or {})
    name = algo.pop("name", None)
    require(name in ALGORITHMS, "algo", f"one of {list(ALGOS)}", name)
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
    run = RunConfig(algo=name, env=EnvConfig(**env), **{k: d[k] for k in RUN_KEYS if k in d})
    return run, spec.config(**algo)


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

    return {
        "algo": {"name": run_cfg.algo, **plain(algo_cfg)},
        "env": plain(run_cfg.env),
        **{k: getattr(run_cfg, k) for k in RUN_KEYS},
    }


def field_comments(cls) -> dict[str, str]:
    """Each field's trailing ``# comment`` in this file: what ``--help`` prints beside it."""
    import inspect
    import re

    out = {}
    for line in inspect.getsource(cls).splitlines():
        m = re.match(r"\s+(\w+): [^=]+= .*?  # (.*)$", line)
        if m:
            out[m.group(1)] = m.group(2)
    return out
