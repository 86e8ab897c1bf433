"""PPO's config record: every option, its default, its help line and its checks."""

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
from rlbench.config.fields import ACTIVATION_NAMES, option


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
