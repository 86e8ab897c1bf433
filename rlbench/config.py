"""Typed, frozen configuration records. Every check names its field and what is allowed, and runs
when the record is built, long before anything is traced or compiled."""

from __future__ import annotations

from dataclasses import dataclass, field, fields

ALGOS = ("ppo", "ppo_base", "sac")
ACTIVATION_NAMES = ("relu", "tanh", "elu", "silu")


class ConfigError(ValueError):
    """A configuration value outside what is allowed."""


def require(ok: bool, name: str, allowed: str, value) -> None:
    if not ok:
        raise ConfigError(f"{name} must be {allowed}; got {value!r}")


def _check_types(obj) -> None:
    """Reject values of the wrong type (hydra passes YAML scalars straight through)."""
    for f in fields(obj):
        value = getattr(obj, f.name)
        kind = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", str(f.type))
        prefix = f"{type(obj).PREFIX}.{f.name}"
        if kind == "bool":
            require(isinstance(value, bool), prefix, "true or false", value)
        elif kind == "int":
            require(
                isinstance(value, int) and not isinstance(value, bool), prefix, "an integer", value
            )
        elif kind == "float":
            require(
                isinstance(value, int | float) and not isinstance(value, bool),
                prefix,
                "a number",
                value,
            )
        elif kind == "str":
            require(isinstance(value, str), prefix, "a string", value)


def _positive(obj, *names: str) -> None:
    for n in names:
        v = getattr(obj, n)
        require(v > 0, f"{type(obj).PREFIX}.{n}", "> 0", v)


def _unit(obj, *names: str) -> None:
    for n in names:
        v = getattr(obj, n)
        require(0.0 <= v <= 1.0, f"{type(obj).PREFIX}.{n}", "in [0, 1]", v)


def _widths(obj, *names: str) -> None:
    for n in names:
        v = tuple(getattr(obj, n))
        require(
            len(v) > 0 and all(isinstance(w, int) and w > 0 for w in v),
            f"{type(obj).PREFIX}.{n}",
            "a non-empty list of positive layer widths",
            v,
        )
        object.__setattr__(obj, n, v)


@dataclass(frozen=True)
class EnvConfig:
    """Which task, which model, and how long an episode may last."""

    PREFIX = "env"
    name: str = "hopper"  # hopper | halfcheetah
    model: str = "gymnasium"  # gymnasium (Gymnasium's v4 model files) | brax (Brax's ports)
    episode_length: int = 1000  # time limit (steps); Gymnasium v4 uses 1000 for both tasks
    solver_iterations: int = 0  # constraint-solver iterations; 0 keeps the model file's value
    ls_iterations: int = 0  # line-search iterations; 0 keeps the model file's value

    def __post_init__(self):
        from rlbench.envs import ENV_NAMES, MODELS

        _check_types(self)
        require(self.name in ENV_NAMES, "env.name", f"one of {list(ENV_NAMES)}", self.name)
        require(self.model in MODELS, "env.model", f"one of {list(MODELS)}", self.model)
        _positive(self, "episode_length")
        require(
            self.solver_iterations >= 0, "env.solver_iterations", ">= 0", self.solver_iterations
        )
        require(self.ls_iterations >= 0, "env.ls_iterations", ">= 0", self.ls_iterations)


@dataclass(frozen=True)
class PPOConfig:
    """PPO. variant 'gae': GAE(lambda) with minibatches and epochs; 'base': returns-to-go minus the
    value baseline, as the study's base PPO."""

    PREFIX = "algo"
    variant: str = "gae"  # gae | base
    total_steps: int = 1_000_000  # environment steps per seed
    num_envs: int = 1  # parallel environments per seed (the study used 1)
    rollout_steps: int = 2048  # steps per environment per iteration
    num_epochs: int = 10  # passes over each rollout
    num_minibatches: int = 32  # minibatches per epoch (study: minibatch = rollout / 32)
    learning_rate: float = 3e-4
    anneal_lr: bool = False  # linear decay of the learning rate to 0 over training
    gamma: float = 0.99
    gae_lambda: float = 0.95  # unused by the base variant
    clip_eps: float = 0.2
    vf_coef: float = 0.5  # c1
    ent_coef: float = 0.01  # c2
    max_grad_norm: float = 0.0  # global-norm gradient clip; 0 disables
    normalize_advantages: bool = True
    learn_std: bool = False  # False: fixed std init_std (study); True: learned state-free log-std
    init_std: float = 0.5
    actor_hidden: tuple = (64, 64)
    critic_hidden: tuple = (64, 64)
    activation: str = "relu"
    normalize_obs: bool = False  # running mean/var observation normalisation
    # rewards divided by the running std of each environment's discounted return, clipped to
    # +-10 (what SB3's VecNormalize and Gymnasium's NormalizeReward do); returns reported raw
    normalize_reward: bool = False
    reward_scale: float = (
        1.0  # multiplies rewards seen by the learner (returns are reported unscaled)
    )
    eval_every: int = 10  # iterations between deterministic evaluations
    eval_episodes: int = 5

    def __post_init__(self):
        _check_types(self)
        require(
            self.variant in ("gae", "base"), "algo.variant", "one of ['gae', 'base']", self.variant
        )
        _positive(self, "total_steps", "num_envs", "rollout_steps", "num_epochs", "num_minibatches")
        _positive(self, "learning_rate", "clip_eps", "init_std", "eval_every", "eval_episodes")
        _positive(self, "reward_scale")
        _unit(self, "gamma", "gae_lambda")
        require(self.vf_coef >= 0, "algo.vf_coef", ">= 0", self.vf_coef)
        require(self.ent_coef >= 0, "algo.ent_coef", ">= 0", self.ent_coef)
        require(
            self.max_grad_norm >= 0, "algo.max_grad_norm", ">= 0 (0 disables)", self.max_grad_norm
        )
        require(
            self.activation in ACTIVATION_NAMES,
            "algo.activation",
            f"one of {list(ACTIVATION_NAMES)}",
            self.activation,
        )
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

    PREFIX = "algo"
    total_steps: int = 1_000_000  # environment steps per seed
    num_envs: int = 1  # parallel environments per seed (the study used 1)
    learning_rate: float = 3e-4  # actor, critics and (unless alpha_learning_rate) temperature
    alpha_learning_rate: float = 0.0  # the temperature's own Adam step size; 0 = learning_rate
    gamma: float = 0.99
    tau: float = 0.005
    batch_size: int = 256
    buffer_size: int = 1_000_000  # transitions per seed
    warmup_steps: int = 5_000  # environment steps with uniform random actions before learning
    updates_per_step: int = 1  # gradient updates per vectorised step of all num_envs environments
    actor_hidden: tuple = (256, 256)
    critic_hidden: tuple = (256, 256)
    activation: str = "relu"
    init_alpha: float = 1.0
    autotune_alpha: bool = True
    target_entropy: float = 0.0  # 0 means the default, minus the action dimension
    max_grad_norm: float = 0.0  # 0 disables
    reward_scale: float = 1.0
    modified_reward: bool = False  # the study's shaping: +1 if the torso z >= 0, else -2
    log_every: int = 1000  # environment steps per seed between rows of metrics (one "iteration")
    eval_every: int = 10  # iterations between deterministic evaluations
    eval_episodes: int = 5

    def __post_init__(self):
        _check_types(self)
        _positive(self, "total_steps", "num_envs", "learning_rate", "batch_size", "buffer_size")
        _positive(self, "updates_per_step", "init_alpha", "log_every", "eval_every")
        _positive(self, "eval_episodes", "reward_scale")
        _unit(self, "gamma", "tau")
        require(self.warmup_steps >= 0, "algo.warmup_steps", ">= 0", self.warmup_steps)
        require(
            self.alpha_learning_rate >= 0,
            "algo.alpha_learning_rate",
            ">= 0 (0 = algo.learning_rate)",
            self.alpha_learning_rate,
        )
        require(
            self.max_grad_norm >= 0, "algo.max_grad_norm", ">= 0 (0 disables)", self.max_grad_norm
        )
        require(
            self.activation in ACTIVATION_NAMES,
            "algo.activation",
            f"one of {list(ACTIVATION_NAMES)}",
            self.activation,
        )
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
            self.buffer_size >= self.batch_size,
            "algo.buffer_size",
            f">= algo.batch_size = {self.batch_size}",
            self.buffer_size,
        )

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


ALGO_CONFIGS = {"ppo": PPOConfig, "ppo_base": PPOConfig, "sac": SACConfig}


@dataclass(frozen=True)
class RunConfig:
    """What one invocation of ``python -m rlbench.run`` does."""

    PREFIX = "run"
    algo: str = "ppo"
    seeds: int = 5  # independent trials, all in one batched program
    seed: int = 0  # base key; trial i uses fold_in(key(seed), i)
    chunk_iterations: int = 0  # iterations per jitted chunk between progress updates; 0 = automatic
    checkpoint_every: int = 0  # chunks between checkpoints; 0 = only at the end
    out_dir: str = "runs"
    devices: str | int = "all"  # devices the seed axis is split over: "all" or a count
    env: EnvConfig = field(default_factory=EnvConfig)

    def __post_init__(self):
        require(self.algo in ALGOS, "algo", f"one of {list(ALGOS)}", self.algo)
        require(
            isinstance(self.seeds, int) and self.seeds > 0,
            "seeds",
            "a positive integer",
            self.seeds,
        )
        require(isinstance(self.seed, int), "seed", "an integer", self.seed)
        require(self.chunk_iterations >= 0, "chunk_iterations", ">= 0", self.chunk_iterations)
        require(self.checkpoint_every >= 0, "checkpoint_every", ">= 0", self.checkpoint_every)
        require(
            self.devices == "all"
            or (isinstance(self.devices, int) and not isinstance(self.devices, bool))
            and self.devices > 0,
            "devices",
            "'all' or a positive integer",
            self.devices,
        )
