"""Typed, frozen configuration records: a run's (``RunConfig``) and an environment's
(``EnvConfig``), the field declaration every record uses (``option``: its default and its help
line), and the iteration arithmetic replay-buffer learners share (``OffPolicySchedule``). The
records are the one source of defaults: hydra's schema and ``--help`` are made from their fields;
every check names its field and what is allowed, and runs when a record is built."""

from __future__ import annotations

from dataclasses import dataclass, field, fields

from rlbench.config.checks import (
    _at_least_zero,
    _check_types,
    _is_int,
    _one_of,
    _positive,
    require,
)
from rlbench.config.fields import MATMUL_PRECISIONS, MAX_EPISODE_LENGTH, option
from rlbench.config.registry import algo_names
from rlbench.config.sweeps import Sweep


@dataclass(frozen=True)
class EnvConfig:
    """Which task, which model, and how long an episode may last."""

    PREFIX = "env."
    name: str = option("hopper", "hopper | halfcheetah | walker2d | ant | pointmass (a test probe)")
    model: str = option("gymnasium", "gymnasium (its v4 model files) | brax (Brax's ports)")
    episode_length: int = option(1000, "time limit in steps (Gymnasium v4: 1000)")
    solver_iterations: int = option(0, "constraint-solver iterations; 0 keeps the model file's")
    ls_iterations: int = option(0, "solver line-search iterations; 0 keeps the model file's")
    rk4: str = option(
        "rolled", "an RK4 body's step: rolled (its 4 stages in one loop) | mjx (mjx.step's)"
    )

    def __post_init__(self):
        from rlbench.envs import ENV_NAMES, MODELS, RK4_STEPS

        _check_types(self)
        _one_of(self, "name", ENV_NAMES)
        _one_of(self, "model", MODELS)
        _one_of(self, "rk4", RK4_STEPS)
        _positive(self, "episode_length")
        require(
            self.episode_length <= MAX_EPISODE_LENGTH,
            "env.episode_length",
            f"<= {MAX_EPISODE_LENGTH:,}",
            self.episode_length,
        )
        _at_least_zero(self, "solver_iterations", "ls_iterations")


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
