"""Where a training step's time goes, phase by phase, measured by isolation and ablation.

Each phase is the algorithm's own function (``rlbench.algos.*``, not a re-implementation) at a
preset's shapes, vmapped over ``--seeds`` seeds and repeated ``--reps`` times inside one jitted
scan, so dispatch is amortised and the per-call cost is time / reps. A running sum of every
phase's outputs is carried, so XLA cannot drop the work. The whole step is timed the same way, and
the sum of the parts is printed beside it as a consistency check.

SAC: environment step, acting (policy sample), buffer insert, buffer sample, critic update, actor
update, temperature update, target update; and two ablations: the critic update with one Q network
instead of two, and the actor update without the entropy term (a deterministic tanh(mean) action,
loss -min Q). These answer the study's four reasons for SAC's cost: the replay buffer, the twin
critics, the temperature tuning and the entropy objective's gradients, each as a share of the
whole per-environment-step cost.

PPO: rollout (and, inside it, the environment steps alone), advantage computation, update epochs,
and the whole iteration.

  python benchmarks/profile.py --small
  python benchmarks/profile.py --presets sac_study,sac_tuned,ppo_study_x32,ppo_tuned --out ...
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from functools import partial

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.common import (  # noqa: E402
    add_overrides_argument,
    compose,
    environment_record,
    print_table,
)
from benchmarks.seeds import PRESETS  # noqa: E402


def _acc(tree):
    import jax
    import jax.numpy as jnp

    return sum(jnp.sum(x.astype(jnp.float32)) for x in jax.tree.leaves(tree))


def sac_phases(cfg, env) -> dict:
    """name -> (one-seed step (state, acc) -> (state, acc), calls of it per vectorised env step)."""
    import jax
    import jax.numpy as jnp
    import optax

    from rlbench import ops
    from rlbench.algos import sac
    from rlbench.buffer import insert, sample
    from rlbench.networks import TwinQ

    a_size = env.action_size
    tx = sac.optimizer(cfg)
    actor, _ = sac.networks(cfg, a_size)
    U = cfg.updates_per_step

    def keyed(state):
        key, sub = jax.random.split(state.key)
        return state.replace(key=key), sub

    def env_step(state, acc):
        state, k = keyed(state)
        action = jax.random.uniform(k, (cfg.num_envs, a_size), minval=-1, maxval=1)
        nxt = jax.vmap(env.step)(state.env_state, action)
        return state.replace(env_state=nxt), acc + nxt.reward.sum()

    def acting(state, acc):
        state, k = keyed(state)
        a, lp = sac.sample_action(actor, state.actor_params, state.env_state.obs, k)
        return state, acc + a.sum() + lp.sum()

    def buffer_insert(state, acc):
        ts = state.env_state
        row = sac.transition_row(ts, ts, jnp.zeros((cfg.num_envs, a_size)) + acc, ts.reward)
        buf = insert(state.buffer, row)
        return state.replace(buffer=buf), acc + buf.position

    def buffer_sample(state, acc):
        state, k = keyed(state)
        return state, acc + _acc(sample(state.buffer, k, cfg.batch_size))

    def batch_of(state):
        # a fixed minibatch (not timed as sampling): the first rows of the buffer
        return jax.tree.map(lambda x: x[: cfg.batch_size, 0], state.buffer.data)

    def critic_update(state, acc):
        state, k = keyed(state)
        (loss, _), grads = jax.value_and_grad(partial(sac.critic_loss, cfg, a_size), has_aux=True)(
            state.critic_params, state, batch_of(state), k
        )
        updates, opt = tx.update(grads, state.critic_opt, state.critic_params)
        params = optax.apply_updates(state.critic_params, updates)
        return state.replace(critic_params=params, critic_opt=opt), acc + loss

    single = TwinQ(cfg.critic_hidden, cfg.activation, num=1)

    def single_critic_update(carry, acc):
        """Ablation: the same update with one Q network; carry (state, params, opt state)."""
        state, params, opt = carry
        state, k = keyed(state)

        def loss_fn(params, batch, key):
            next_a, next_lp = sac.sample_action(actor, state.actor_params, batch["next_obs"], key)
            nq = single.apply(params["target"], batch["next_obs"], next_a)[0]
            target = batch["reward"] + cfg.gamma * (1 - batch["terminated"]) * (
                nq - jnp.exp(state.log_alpha) * next_lp
            )
            q = single.apply(params["online"], batch["obs"], batch["action"])[0]
            return jnp.mean(jnp.square(q - jax.lax.stop_gradient(target)))

        loss, grads = jax.value_and_grad(loss_fn)(params, batch_of(state), k)
        grads = {"online": grads["online"], "target": jax.tree.map(jnp.zeros_like, grads["target"])}
        updates, opt = tx.update(grads, opt, params)
        return (state, optax.apply_updates(params, updates), opt), acc + loss

    def actor_update(state, acc, entropy=True):
        state, k = keyed(state)
        obs = batch_of(state)["obs"]
        if entropy:
            loss_fn = partial(sac.actor_loss, cfg, a_size)
        else:  # ablation: no entropy term, no log-probability, a deterministic tanh(mean) action

            def loss_fn(params, st, obs, key):
                mean, _ = actor.apply(params, obs)
                q = sac.networks(cfg, a_size)[1].apply(st.critic_params, obs, jnp.tanh(mean))
                return -jnp.min(q, axis=0).mean(), jnp.zeros(obs.shape[0])

        (loss, _), grads = jax.value_and_grad(loss_fn, has_aux=True)(
            state.actor_params, state, obs, k
        )
        updates, opt = tx.update(grads, state.actor_opt, state.actor_params)
        params = optax.apply_updates(state.actor_params, updates)
        return state.replace(actor_params=params, actor_opt=opt), acc + loss

    def temperature_update(state, acc):
        lp = batch_of(state)["reward"] + acc * 0  # a [B] stand-in for log pi
        target = sac.target_entropy(cfg, a_size)
        g = jax.grad(sac.alpha_loss)(state.log_alpha, lp, target)
        updates, opt = sac.temperature_optimizer(cfg).update(g, state.alpha_opt, state.log_alpha)
        la = optax.apply_updates(state.log_alpha, updates)
        return state.replace(log_alpha=la, alpha_opt=opt), acc + la

    def target_update(state, acc):
        t = ops.soft_update(state.target_critic_params, state.critic_params, cfg.tau)
        return state.replace(target_critic_params=t), acc + _acc(t) * 0 + 1.0

    def gradient_update(state, acc):
        state, m = sac.gradient_update(cfg, a_size, state)
        return state, acc + m["critic_loss"]

    def whole_step(state, acc):  # what one vectorised environment step of training costs
        state, _ = sac.env_step(cfg, env, state, random_actions=False)
        state, m = jax.lax.scan(partial(sac.gradient_update, cfg, a_size), state, None, length=U)
        return state, acc + m["critic_loss"].sum()

    return {
        "env step": (env_step, 1),
        "acting (policy sample)": (acting, 1),
        "buffer insert": (buffer_insert, 1),
        "buffer sample": (buffer_sample, U),
        "critic update (twin Q)": (critic_update, U),
        "actor update": (actor_update, U),
        "temperature update": (temperature_update, U),
        "target update": (target_update, U),
        "ablation: critic update, one Q": (single_critic_update, U),
        "ablation: actor update, no entropy": (partial(actor_update, entropy=False), U),
        "whole update (sample+critic+actor+alpha+target)": (gradient_update, U),
        "WHOLE STEP": (whole_step, 1),
    }, single


PARTS = {
    "sac": [
        "env step",
        "acting (policy sample)",
        "buffer insert",
        "buffer sample",
        "critic update (twin Q)",
        "actor update",
        "temperature update",
        "target update",
    ],
    "ppo": ["rollout", "advantages", "update epochs"],
}
# the environment steps alone, in the same program shape and batch as training: the ceiling
CEILING = {"sac": "env step", "ppo": "env steps alone (inside rollout)"}


def ppo_phases(cfg, env) -> dict:
    import jax

    from rlbench.algos import ppo
    from rlbench.normalize import apply_stats

    _, critic = ppo.networks(cfg, env.action_size)

    def env_steps_alone(state, acc):
        def one(carry, _):
            ts, key = carry
            key, k = jax.random.split(key)
            action = jax.random.uniform(k, (cfg.num_envs, env.action_size), minval=-1, maxval=1)
            nxt = jax.vmap(env.step)(ts, action)
            return (nxt, key), nxt.reward.sum()

        (ts, key), r = jax.lax.scan(
            one, (state.env_state, state.key), None, length=cfg.rollout_steps
        )
        return state.replace(env_state=ts, key=key), acc + r.sum()

    def rollout(state, acc):
        state, traj = ppo.rollout(cfg, env, state)
        return state, acc + traj.reward.sum()

    def advantages(state_traj, acc):
        state, traj = state_traj
        stats = ppo._stats(cfg, state)
        nv = critic.apply(state.params["critic"], apply_stats(stats, traj.final_obs))
        adv, tgt = ppo.advantages_and_targets(cfg, traj, nv + acc * 0)
        return (state, traj), acc + adv.mean() + tgt.mean()

    def update_epochs(state_batch, acc):
        state, batch = state_batch
        state, diag = ppo.learn(cfg, env.action_size, state, batch)
        return (state, batch), acc + diag["policy_loss"]

    def whole(state, acc):
        state, m = ppo.update(cfg, env, state)
        return state, acc + m["policy_loss"]

    return {
        "rollout": (rollout, 1),
        "env steps alone (inside rollout)": (env_steps_alone, 1),
        "advantages": (advantages, 1),
        "update epochs": (update_epochs, 1),
        "WHOLE STEP": (whole, 1),
    }


def ppo_inputs(cfg, env, state):
    """One seed's rollout [T, E, ...] and its flat batch, inputs of the advantage and learning
    phases (the batch's advantages and targets are stand-ins: their values do not change the cost)."""
    from rlbench.algos import ppo

    traj = ppo.rollout(cfg, env, state)[1]
    flat = lambda x: x.reshape((cfg.batch_size,) + x.shape[2:])
    batch = {
        "obs": flat(traj.obs),
        "action": flat(traj.action),
        "log_prob": flat(traj.log_prob),
        "advantage": flat(traj.reward),
        "target": flat(traj.reward),
    }
    return traj, batch


def build_programs(label: str, seeds: int, reps: dict, extra: list[str] = ()):
    """[(phase, calls per step, compiled, args maker)] for one preset; `extra`: hydra overrides
    applied after the preset's (``--overrides``)."""
    import jax
    import jax.numpy as jnp

    from rlbench import envs
    from rlbench.algos import module_for
    from rlbench.parallel import over_seeds, seed_keys

    run_cfg, cfg = compose([*PRESETS[label], *extra, f"seeds={seeds}"])
    env = envs.from_config(run_cfg.env)
    mod = module_for(run_cfg.algo)
    keys = seed_keys(0, seeds)
    state0 = jax.jit(over_seeds(lambda k: mod.init(cfg, env, k)))(keys)
    algo = "sac" if run_cfg.algo == "sac" else "ppo"
    if algo == "sac":
        phases, single = sac_phases(cfg, env)

        def single_init(k):
            online = single.init(k, jnp.zeros(env.observation_size), jnp.zeros(env.action_size))
            params = {"online": online, "target": online}
            return params, mod.optimizer(cfg).init(params)

        sp, so = jax.jit(over_seeds(single_init))(keys)
        inputs = {name: state0 for name in phases}
        inputs["ablation: critic update, one Q"] = (state0, sp, so)
    else:
        phases = ppo_phases(cfg, env)
        traj, batch = jax.jit(over_seeds(lambda s: ppo_inputs(cfg, env, s)))(state0)
        inputs = {name: state0 for name in phases}
        inputs["advantages"] = (state0, traj)
        inputs["update epochs"] = (state0, batch)
    programs = []
    for name, (fn, calls) in phases.items():
        n = reps["whole"] if name == "WHOLE STEP" else reps.get(name, reps["default"])

        def looped(carry, fn=fn, n=n):
            def body(c, _):
                return fn(*c), None

            (out, acc), _ = jax.lax.scan(body, (carry, jnp.float32(0.0)), None, length=n)
            return out, acc

        prog = jax.jit(over_seeds(looped))
        programs.append((name, calls, n, prog, inputs[name]))
    return algo, cfg, programs


def measure(label, seeds, reps, repeats, workers, extra=()) -> list[dict]:
    import jax

    algo, cfg, programs = build_programs(label, seeds, reps, extra)
    t0 = time.perf_counter()

    def compile_one(p):
        name, calls, n, prog, x = p
        t = time.perf_counter()
        c = prog.lower(x).compile()
        return c, time.perf_counter() - t

    with ThreadPoolExecutor(max(1, workers)) as pool:
        compiled = list(pool.map(compile_one, programs))
    print(f"[{label}] compiled {len(programs)} programs in {time.perf_counter() - t0:.0f} s")
    rows = []
    for (name, calls, n, _, x), (c, compile_s) in zip(programs, compiled, strict=True):
        times = []
        for _ in range(repeats):
            t = time.perf_counter()
            jax.block_until_ready(c(x))
            times.append(time.perf_counter() - t)
        per_call = statistics.median(times) / n
        rows.append(
            {
                "preset": label,
                "phase": name,
                "calls_per_step": calls,
                "reps": n,
                "compile_s": round(compile_s, 2),
                "ms_per_call": 1000 * per_call,
                "ms_per_step": 1000 * per_call * calls,
                "times_s": times,
            }
        )
    whole = next(r for r in rows if r["phase"] == "WHOLE STEP")["ms_per_step"]
    parts = sum(r["ms_per_step"] for r in rows if r["phase"] in PARTS[algo])
    for r in rows:
        r["share_of_step"] = r["ms_per_step"] / whole
    rows.append(
        {
            "preset": label,
            "phase": "sum of the parts",
            "ms_per_step": parts,
            "share_of_step": parts / whole,
        }
    )
    get = {r["phase"]: r["ms_per_step"] for r in rows}
    rows.append(  # issue 9's target: training reaches >= half the raw physics rate at this batch
        {
            "preset": label,
            "phase": "training / physics ceiling (same batch)",
            "ms_per_step": None,
            "share_of_step": get[CEILING[algo]] / whole,
        }
    )
    if algo == "sac":
        answers = {
            "replay buffer (insert + sample)": get["buffer insert"] + get["buffer sample"],
            "twin critics (twin minus one Q)": get["critic update (twin Q)"]
            - get["ablation: critic update, one Q"],
            "temperature tuning": get["temperature update"],
            "entropy objective's gradients (actor with minus without)": get["actor update"]
            - get["ablation: actor update, no entropy"],
        }
        for k, v in answers.items():
            rows.append(
                {
                    "preset": label,
                    "phase": f"study's reason: {k}",
                    "ms_per_step": v,
                    "share_of_step": v / whole,
                }
            )
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--small", action="store_true", help="probe-task presets for a CPU check")
    p.add_argument("--presets", default="sac_study,sac_tuned,ppo_study_x32,ppo_tuned")
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--reps", type=int, default=50, help="repetitions of a phase in one program")
    p.add_argument("--whole-reps", type=int, default=10, help="repetitions of the whole step")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--compile-workers", type=int, default=4)
    add_overrides_argument(p)
    p.add_argument(
        "--out", default=None, help="JSON path (default benchmarks/results/profile.json)"
    )
    args = p.parse_args(argv)
    if args.small:
        args.presets, args.seeds, args.reps, args.whole_reps = "sac_small,ppo_small", 2, 3, 2
        args.repeats = 2
    labels = args.presets.split(",")
    for label in labels:
        if label not in PRESETS:
            p.error(f"--presets: {label!r} is not one of {sorted(PRESETS)}")
    out = args.out or os.path.join(os.path.dirname(__file__), "results", "profile.json")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    header = {
        **environment_record(sys.argv),
        "seeds": args.seeds,
        "overrides": args.overrides,
        "presets": {},
    }
    reps = {
        "default": args.reps,
        "whole": args.whole_reps,
        "rollout": args.whole_reps,
        "env steps alone (inside rollout)": args.whole_reps,
        "update epochs": args.whole_reps,
    }
    rows = []
    for label in labels:
        header["presets"][label] = PRESETS[label]
        rows += measure(label, args.seeds, reps, args.repeats, args.compile_workers, args.overrides)
        with open(out, "w") as f:
            json.dump({**header, "results": rows}, f, indent=2)
    print_table(rows, ["preset", "phase", "ms_per_step", "share_of_step", "compile_s"])
    return {**header, "results": rows}


if __name__ == "__main__":
    main()
