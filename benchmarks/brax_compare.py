"""rlbench against Brax's own trainers: same environment, same device, same env steps, matched
hyperparameters, in one process.

Brax's ``ppo.train`` and ``sac.train`` drive rlbench's MJX environment directly (it implements
Brax's ``Env``), wrapped by Brax's own episode/auto-reset wrappers. One seed each (Brax trains one
seed per call). Reported per algorithm: each trainer's total wall-clock (compile included), its
steady-state time (from the second progress callback to the last for Brax; the chunks after the
first for rlbench), the ratio rlbench / Brax of both, and final evaluation returns. Brax's
steady-state span includes the evaluations it runs at each progress point; rlbench's chunks
include its own periodic evaluations (none at --small size).

What is matched: environments per step, rollout/unroll length, minibatch count and size, epochs
(PPO) or updates per step and batch (SAC), learning rate, discount, GAE lambda, clip, entropy
cost, gradient clipping, observation normalisation, network widths and activation, warm-up and
buffer size, total env steps. What is not: each library's policy parameterisation (Brax uses a
tanh-squashed Gaussian with a state-dependent std for PPO; rlbench a Gaussian with a learned
state-independent log-std), time-limit handling (Brax masks truncated steps out of GAE; rlbench
bootstraps from the last state's value) and evaluation schedule. SAC's temperature is matched
to Brax 0.14.2's (Adam at 3e-4 toward an entropy of -0.5 x the action dimension), which is not
the tuned preset's (the networks' learning rate, minus the action dimension). rlbench runs whole
iterations, and Brax is asked for the steps rlbench made; each side's steps are recorded.

JAX 0.11 removed ``jax.device_put_replicated``, which Brax 0.14.2 calls; a shim with the same
meaning is installed when it is missing, and the output says so.

  python benchmarks/brax_compare.py --small     # ~8 min on 2 CPU cores (Brax's compiles); not in CI

  python benchmarks/brax_compare.py --algos ppo --steps 5000000 --out ...
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import asdict, dataclass

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.common import (  # noqa: E402
    add_overrides_argument,
    compose,
    environment_record,
    print_table,
)


def install_shim() -> bool:
    """jax.device_put_replicated(x, devices) for JAX versions that removed it. Returns whether
    the shim was needed."""
    import jax
    import jax.numpy as jnp

    if hasattr(jax, "device_put_replicated"):
        return False

    def device_put_replicated(x, devices):
        mesh = jax.sharding.Mesh(devices, ("replica",))
        sharding = jax.sharding.NamedSharding(mesh, jax.sharding.PartitionSpec("replica"))
        return jax.tree.map(
            lambda a: jax.device_put(jnp.stack([jnp.asarray(a)] * len(devices)), sharding), x
        )

    jax.device_put_replicated = device_put_replicated
    return True


def brax_ppo_kwargs(cfg, episode_length: int, steps: int) -> dict:
    """Brax ppo.train arguments for an rlbench PPOConfig (one seed)."""
    from brax.training.agents.ppo import networks as ppo_networks

    trajectories = cfg.num_envs  # one unroll of every environment per training step
    assert trajectories % cfg.num_minibatches == 0
    return dict(
        num_timesteps=steps,
        episode_length=episode_length,
        num_envs=cfg.num_envs,
        unroll_length=cfg.rollout_steps,
        batch_size=trajectories // cfg.num_minibatches,
        num_minibatches=cfg.num_minibatches,
        num_updates_per_batch=cfg.num_epochs,
        learning_rate=cfg.learning_rate,
        entropy_cost=cfg.ent_coef,
        discounting=cfg.gamma,
        gae_lambda=cfg.gae_lambda,
        clipping_epsilon=cfg.clip_eps,
        vf_loss_coefficient=cfg.vf_coef,
        max_grad_norm=cfg.max_grad_norm or None,
        normalize_observations=cfg.normalize_obs,
        normalize_advantage=cfg.normalize_advantages,
        reward_scaling=cfg.reward_scale,
        # Brax's default: its EpisodeWrapper marks time-limit steps as truncation and its GAE masks
        # them; bootstrap_on_timeout would need the environment to set info["time_out"] itself
        bootstrap_on_timeout=False,
        network_factory=lambda obs, act, preprocess_observations_fn: ppo_networks.make_ppo_networks(
            obs,
            act,
            preprocess_observations_fn=preprocess_observations_fn,
            policy_hidden_layer_sizes=tuple(cfg.actor_hidden),
            value_hidden_layer_sizes=tuple(cfg.critic_hidden),
            activation=_activation(cfg.activation),
        ),
    )


def brax_sac_kwargs(cfg, episode_length: int, steps: int) -> dict:
    from brax.training.agents.sac import networks as sac_networks

    return dict(
        num_timesteps=steps,
        episode_length=episode_length,
        num_envs=cfg.num_envs,
        learning_rate=cfg.learning_rate,
        discounting=cfg.gamma,
        batch_size=cfg.batch_size,
        tau=cfg.tau,
        min_replay_size=cfg.warmup_steps,
        max_replay_size=cfg.buffer_size,
        grad_updates_per_step=cfg.updates_per_step,
        reward_scaling=cfg.reward_scale,
        normalize_observations=False,
        network_factory=lambda observation_size, action_size, preprocess_observations_fn, **_: (
            sac_networks.make_sac_networks(
                observation_size,
                action_size,
                preprocess_observations_fn=preprocess_observations_fn,
                hidden_layer_sizes=tuple(cfg.actor_hidden),
                activation=_activation(cfg.activation),
            )
        ),
    )


def _activation(name: str):
    import flax.linen as nn

    return {"relu": nn.relu, "silu": nn.swish, "tanh": nn.tanh, "elu": nn.elu}[name]


def check_sac_temperature(run_cfg, cfg, env) -> None:
    """Brax's SAC aims its temperature at -0.5 x the action dimension: the rlbench side must too."""
    from rlbench.algos.sac.learner import target_entropy

    aimed = target_entropy(cfg, env.action_size)  # null in the config means -action_size
    if aimed != -0.5 * env.action_size:
        raise SystemExit(
            f"algo.target_entropy={cfg.target_entropy} (an entropy target of {aimed}): Brax's"
            f" SAC aims at -0.5 x the action dimension, {-0.5 * env.action_size} for"
            f" {run_cfg.env.name}; pass that override"
        )


@dataclass(frozen=True)
class Counterpart:
    """Brax's trainer of an rlbench algorithm: its module, the keyword arguments that match an
    rlbench config (``(cfg, episode_length, steps) -> dict``) and a check of what cannot be
    matched by arguments (``(run_cfg, cfg, env)``, raising SystemExit), run before training."""

    trainer: str
    kwargs: object
    check: object = None


# the trainers Brax 0.14.2 has, by the rlbench algorithm each is matched to
COUNTERPARTS = {
    "ppo": Counterpart("brax.training.agents.ppo.train", brax_ppo_kwargs),
    "sac": Counterpart("brax.training.agents.sac.train", brax_sac_kwargs, check_sac_temperature),
}


def counterpart(algo: str) -> Counterpart:
    if algo not in COUNTERPARTS:
        raise SystemExit(
            f"brax_compare.py: algo={algo} has no Brax trainer to compare with;"
            f" those with one: {sorted(COUNTERPARTS)}"
        )
    return COUNTERPARTS[algo]


def run_brax(algo: str, cfg, env, episode_length: int, steps: int, num_evals: int) -> dict:
    import importlib

    match = counterpart(algo)
    brax_train = importlib.import_module(match.trainer)
    kwargs = match.kwargs(cfg, episode_length, steps)
    stamps = []

    def progress(step, metrics):
        stamps.append(
            (time.perf_counter(), int(step), float(metrics.get("eval/episode_reward", 0)))
        )

    t0 = time.perf_counter()
    brax_train.train(environment=env, num_evals=num_evals, seed=0, progress_fn=progress, **kwargs)
    total = time.perf_counter() - t0
    # stamps[0] is the evaluation before training; [1] follows the first epoch (compile included)
    steady = stamps[-1][0] - stamps[1][0] if len(stamps) > 2 else None
    steady_steps = stamps[-1][1] - stamps[1][1] if len(stamps) > 2 else None
    return {
        "total_s": total,
        "steady_s": steady,
        "steady_env_steps": steady_steps,
        "steady_env_steps_per_s": steady_steps / steady if steady else None,
        "final_eval_return": stamps[-1][2],
        "env_steps": stamps[-1][1],
        "eval_curve": [(s, r) for _, s, r in stamps],
        "kwargs": {k: v for k, v in kwargs.items() if k != "network_factory"},
    }


def chunk_length(iterations: int, chunks: int) -> int:
    """Iterations per compiled chunk: a divisor of ``iterations`` (so every iteration runs in
    one compiled program) giving the chunk count nearest ``chunks``, at least two chunks where
    there are two iterations (the first chunk includes compiling; the steady span is the rest)."""
    divisors = [d for d in range(1, iterations + 1) if iterations % d == 0]
    if iterations > 1:
        divisors = [d for d in divisors if iterations // d >= 2]
    return min(divisors, key=lambda d: (abs(iterations / d - chunks), d))


def run_rlbench(algo: str, overrides: list[str], steps: int, chunks: int) -> dict:
    import jax

    from rlbench.storage.results import final_returns
    from rlbench.training.programs import Programs

    run_cfg, cfg = compose([*overrides, "seeds=1", f"total_steps={steps}"])
    programs = Programs.of(run_cfg, cfg)  # a run's own programs (rlbench.programs)
    env = programs.env
    check = counterpart(algo).check
    if check is not None:
        check(run_cfg, cfg, env)
    iters = cfg.num_iterations
    per_chunk = chunk_length(iters, chunks)
    t0 = time.perf_counter()
    state = programs.init()
    chunk_times, metrics, done = [], [], 0
    while done + per_chunk <= iters:
        t = time.perf_counter()  # the first chunk includes its compile, as Brax's first does
        programs.compile_chunk(per_chunk, state)
        state, m = programs.run_chunk(state, done, per_chunk)
        metrics.append(jax.tree.map(lambda x: jax.device_get(x), m))
        chunk_times.append(time.perf_counter() - t)
        done += per_chunk
    total = time.perf_counter() - t0
    import numpy as np

    merged = {k: np.concatenate([m[k] for m in metrics], 1) for k in metrics[0]}
    steady = sum(chunk_times[1:]) if len(chunk_times) > 1 else None
    steady_steps = (len(chunk_times) - 1) * per_chunk * cfg.steps_per_iteration
    return (
        {
            "total_s": total,
            "steady_s": steady,
            "steady_env_steps": steady_steps,
            "steady_env_steps_per_s": steady_steps / steady if steady else None,
            "final_eval_return": float(final_returns(merged)[0]),
            "env_steps": done * cfg.steps_per_iteration,
        },
        run_cfg,
        cfg,
        env,
    )


TABLE_COLUMNS = [
    "algo",
    "env_steps",
    "brax_env_steps",
    "rlbench_total_s",
    "brax_total_s",
    "total_ratio",
    "total_ratio_per_step",
    "steady_ratio",
    "rlbench_return",
    "brax_return",
]

# Brax 0.14.2's SAC temperature (sac/losses.py, train.py): Adam at 3e-4 toward an entropy of
# -0.5 x the action dimension, HalfCheetah's 6 actions here (run_rlbench checks the dimension)
BRAX_SAC_TEMPERATURE = ["algo.alpha_learning_rate=3e-4", "algo.target_entropy=-3.0"]

PRESETS = {
    "ppo": ["experiment=tuned_ppo_halfcheetah", "algo.eval_every=50"],
    "sac": ["experiment=brax_sac_halfcheetah", *BRAX_SAC_TEMPERATURE],
    "ppo_small": [
        "algo=ppo",
        "env=halfcheetah",
        "algo.num_envs=8",
        "algo.rollout_steps=8",
        "algo.num_minibatches=4",
        "algo.num_epochs=2",
        "algo.actor_hidden=[16,16]",
        "algo.critic_hidden=[16,16]",
        "algo.eval_every=1000000",
    ],
    "sac_small": [
        "algo=sac",
        "env=halfcheetah",
        "algo.num_envs=4",
        "algo.batch_size=16",
        "algo.buffer_size=1000",
        "algo.warmup_steps=40",
        "algo.log_every=40",
        "algo.actor_hidden=[16,16]",
        "algo.critic_hidden=[16,16]",
        "algo.eval_every=1000000",
        *BRAX_SAC_TEMPERATURE,
    ],
}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--small", action="store_true", help="tiny sizes for a CPU check")
    p.add_argument("--algos", default="ppo,sac")
    p.add_argument("--steps", type=int, default=5_000_000, help="env steps per trainer")
    p.add_argument("--evals", type=int, default=5, help="Brax progress points (num_evals)")
    p.add_argument("--episode-length", type=int, default=1000)
    add_overrides_argument(p)
    p.add_argument("--out", default=None)
    args = p.parse_args(argv)
    suffix = "_small" if args.small else ""
    if args.small:
        args.steps, args.evals, args.episode_length = 640, 3, 20
    shim = install_shim()
    print(f"jax.device_put_replicated shim installed: {shim}", flush=True)
    out = args.out or os.path.join(os.path.dirname(__file__), "results", "brax_compare.json")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    header = {**environment_record(sys.argv), "device_put_replicated_shim": shim}
    rows = []

    def write(**extra):
        with open(out, "w") as f:
            json.dump({**header, "results": rows, **extra}, f, indent=2, default=float)

    for algo in args.algos.split(","):
        overrides = [
            *PRESETS[algo + suffix],
            *args.overrides,
            f"env.episode_length={args.episode_length}",
        ]
        mine, run_cfg, cfg, env = run_rlbench(algo, overrides, args.steps, args.evals - 1)
        print(f"[{algo}] rlbench: {mine['total_s']:.1f} s, return {mine['final_eval_return']:.1f}")
        write(partial={"algo": algo, "rlbench": mine})  # kept if Brax's trainer does not finish
        # Brax is asked for the steps rlbench made (whole iterations), not the steps asked for
        theirs = run_brax(algo, cfg, env.env, args.episode_length, mine["env_steps"], args.evals)
        print(f"[{algo}] brax: {theirs['total_s']:.1f} s, return {theirs['final_eval_return']:.1f}")
        row = {
            "algo": algo,
            "env": run_cfg.env.name,
            # solver limits included (the preset's own, or --overrides')
            "env_config": asdict(run_cfg.env),
            "env_steps": mine["env_steps"],
            "brax_env_steps": theirs["env_steps"],
            "rlbench_total_s": mine["total_s"],
            "brax_total_s": theirs["total_s"],
            "total_ratio": mine["total_s"] / theirs["total_s"],
            "total_ratio_per_step": (mine["total_s"] / mine["env_steps"])
            / (theirs["total_s"] / theirs["env_steps"]),
            "rlbench_steady_sps": mine["steady_env_steps_per_s"],
            "brax_steady_sps": theirs["steady_env_steps_per_s"],
            "steady_ratio": (
                theirs["steady_env_steps_per_s"] / mine["steady_env_steps_per_s"]
                if mine["steady_env_steps_per_s"] and theirs["steady_env_steps_per_s"]
                else None
            ),
            "rlbench_return": mine["final_eval_return"],
            "brax_return": theirs["final_eval_return"],
            "rlbench": mine,
            "brax": theirs,
            "overrides": overrides,
        }
        rows.append(row)
        write()
    print("steady_ratio = rlbench wall-clock / Brax wall-clock for the same steps after compiling")
    print_table(rows, TABLE_COLUMNS)
    return {**header, "results": rows}


if __name__ == "__main__":
    main()
