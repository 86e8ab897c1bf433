"""SAC's config record: every option, its default, its help line and its checks."""

from __future__ import annotations

from dataclasses import dataclass

from rlbench.config.checks import (
    _at_least_zero,
    _check_types,
    _one_of,
    _positive,
    _steps,
    _unit,
    _widths,
    require,
)
from rlbench.config.fields import ACTIVATION_NAMES, UPDATE_PRECISIONS, option
from rlbench.config.records import OffPolicySchedule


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
    # the critics' target and the actor's step both run the actor on the same minibatch before
    # it moves: one pass over both observation sets computes the two with 3 fewer dots per update
    shared_actor_pass: bool = option(
        False, "one actor pass over a minibatch's next and current observations per update"
    )
    update_precision: str = option(
        "process", "dot algorithm of the gradient updates (process: the run's matmul_precision)"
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
        _one_of(self, "update_precision", UPDATE_PRECISIONS)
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
