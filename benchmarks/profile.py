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
  python benchmarks/profile.py --presets sac_study,sac_brax_form,ppo_study_x32,ppo_tuned --out ...
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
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


@dataclass(frozen=True)
class SacProbe:
    """What every SAC phase below reads besides its (state, acc) carry: the algorithm's own
    spec (config, networks, optimisers), the environment, and the one-Q critic of the
    ablation. Each phase is a one-seed step (probe, state, acc) -> (state, acc); ``acc`` is a
    float32 scalar running sum of the phase's outputs, so XLA cannot drop the work."""

    sp: object
    env: object
    single: object

    @property
    def cfg(self):
        return self.sp.cfg

    @property
    def a_size(self) -> int:
        return self.env.action_size


def _keyed(state):
    """state -> (state with its key advanced, a fresh subkey)."""
    import jax

    key, sub = jax.random.split(state.key)
    return state.replace(key=key), sub


def _batch_of(p: SacProbe, state):
    """A fixed minibatch of [batch_size, ...] rows (not timed as sampling): the buffer's first rows,
    environment column 0."""
    import jax

    return jax.tree.map(lambda x: x[: p.cfg.batch_size, 0], state.buffer.data)


def _sac_env_step(p: SacProbe, state, acc):
    """One vectorised step of the num_envs environments under uniform random [E, A] actions."""
    import jax

    state, k = _keyed(state)
    action = jax.random.uniform(k, (p.cfg.num_envs, p.a_size), minval=-1, maxval=1)
    nxt = jax.vmap(p.env.step)(state.env_state, action)
    return state.replace(env_state=nxt), acc + nxt.reward.sum()


def _sac_acting(p: SacProbe, state, acc):
    """The policy's tanh-Gaussian sample and log-probability for the [E, obs] observations."""
    from rlbench.algos import sac_learner

    state, k = _keyed(state)
    a, lp = sac_learner.sample_action(
        p.sp.actor, state.learner.actor_params, state.env_state.obs, k
    )
    return state, acc + a.sum() + lp.sum()


def _sac_buffer_insert(p: SacProbe, state, acc):
    """One [E]-row write into the circular replay buffer."""
    import jax.numpy as jnp

    from rlbench.algos import sac
    from rlbench.buffer import insert

    ts = state.env_state
    row = sac.transition_row(ts, ts, jnp.zeros((p.cfg.num_envs, p.a_size)) + acc, ts.reward)
    buf = insert(state.buffer, row)
    return state.replace(buffer=buf), acc + buf.position


def _sac_buffer_sample(p: SacProbe, state, acc):
    """One uniform [batch_size] sample of the written rows."""
    from rlbench.buffer import sample

    state, k = _keyed(state)
    return state, acc + _acc(sample(state.buffer, k, p.cfg.batch_size))


def _sac_critic_update(p: SacProbe, state, acc):
    """One Adam step of the twin critics on the fixed minibatch (the algorithm's critic_step)."""
    from rlbench.algos import sac_learner

    state, k = _keyed(state)
    learner, m = sac_learner.critic_step(p.sp, state.learner, _batch_of(p, state), k)
    return state.replace(learner=learner), acc + m["critic_loss"]


def _single_q_loss(p: SacProbe, state, params, batch, key):
    """The ablation's soft Bellman loss (scalar) with one Q network and its target copy: the
    algorithm's own target (``sac_learner.soft_target``) of one critic instead of two."""
    import jax
    import jax.numpy as jnp

    from rlbench.algos import sac_learner

    target_q = partial(p.single.apply, params["target"])
    target = sac_learner.soft_target(p.sp, target_q, state.learner, batch, key)
    q = p.single.apply(params["online"], batch["obs"], batch["action"])[0]
    return jnp.mean(jnp.square(q - jax.lax.stop_gradient(target)))


def _sac_single_critic_update(p: SacProbe, carry, acc):
    """Ablation: the critic update with one Q network; carry (state, params, opt state)."""
    import jax
    import jax.numpy as jnp
    import optax

    state, params, opt = carry
    state, k = _keyed(state)
    loss, grads = jax.value_and_grad(partial(_single_q_loss, p, state))(
        params, _batch_of(p, state), k
    )
    grads = {"online": grads["online"], "target": jax.tree.map(jnp.zeros_like, grads["target"])}
    updates, opt = p.sp.tx.update(grads, opt, params)
    return (state, optax.apply_updates(params, updates), opt), acc + loss


def _no_entropy_actor_loss(p: SacProbe, params, state, obs, key):
    """Ablation: -min Q at the deterministic tanh(mean) action of the [B, obs] batch, no entropy
    term and no log-probability; (loss, [B] zeros) like ``sac.actor_loss``."""
    import jax.numpy as jnp

    mean, _ = p.sp.actor.apply(params, obs)
    q = p.sp.critic.apply(state.learner.critic_params, obs, jnp.tanh(mean))
    return -jnp.min(q, axis=0).mean(), jnp.zeros(obs.shape[0])


def _sac_actor_update(p: SacProbe, state, acc, entropy=True):
    """One Adam step of the actor on the fixed minibatch's observations (the algorithm's
    actor_step; ``entropy=False``: the no-entropy ablation)."""
    import jax
    import optax

    from rlbench.algos import sac_learner

    state, k = _keyed(state)
    obs = _batch_of(p, state)["obs"]
    learner = state.learner
    if entropy:
        learner, _, m = sac_learner.actor_step(p.sp, learner, obs, k)
        return state.replace(learner=learner), acc + m["actor_loss"]
    loss_fn = partial(_no_entropy_actor_loss, p)
    (loss, _), grads = jax.value_and_grad(loss_fn, has_aux=True)(
        learner.actor_params, state, obs, k
    )
    updates, opt = p.sp.tx.update(grads, learner.actor_opt, learner.actor_params)
    params = optax.apply_updates(learner.actor_params, updates)
    return state.replace(learner=learner.replace(actor_params=params, actor_opt=opt)), acc + loss


def _sac_temperature_update(p: SacProbe, state, acc):
    """One Adam step of log alpha toward the target entropy (the algorithm's temperature_step),
    with a [B] stand-in for log pi."""
    from rlbench.algos import sac_learner

    lp = _batch_of(p, state)["reward"] + acc * 0
    learner, m = sac_learner.temperature_step(p.sp, state.learner, lp)
    return state.replace(learner=learner), acc + m["alpha"]


def _sac_target_update(p: SacProbe, state, acc):
    """One Polyak update of the target critics (the algorithm's target_step)."""
    from rlbench.algos import sac_learner

    learner = sac_learner.target_step(p.sp, state.learner)
    return state.replace(learner=learner), acc + _acc(learner.target_critic_params) * 0 + 1.0


def _sac_gradient_update(p: SacProbe, state, acc):
    """The algorithm's whole update: sample, critic, actor, temperature, target."""
    from rlbench.algos import sac

    (learner, key), m = sac.gradient_update(p.sp, state.buffer, (state.learner, state.key))
    return state.replace(learner=learner, key=key), acc + m["critic_loss"]


def _sac_whole_step(p: SacProbe, state, acc):
    """What one vectorised environment step of training costs: the step, then its
    updates_per_step gradient updates."""
    from rlbench.algos import sac

    state, _ = sac.env_step(p.sp, p.env, state, random_actions=False)
    (learner, key), m = sac.updates(p.sp, state)
    return state.replace(learner=learner, key=key), acc + m["critic_loss"].sum()


def _single_q(cfg):
    """The ablation's critic: one Q network where the algorithm has two."""
    from rlbench.networks import TwinQ

    return TwinQ(cfg.critic_hidden, cfg.activation, num=1, layer_norm=cfg.critic_layer_norm)


def sac_phases(cfg, env) -> dict:
    """name -> (one-seed step (state, acc) -> (state, acc), calls of it per vectorised env step)."""
    from rlbench.algos import sac_learner

    p = SacProbe(sac_learner.spec(cfg, env.action_size), env, _single_q(cfg))
    U = cfg.updates_per_step
    phases = {
        "env step": (_sac_env_step, 1),
        "acting (policy sample)": (_sac_acting, 1),
        "buffer insert": (_sac_buffer_insert, 1),
        "buffer sample": (_sac_buffer_sample, U),
        "critic update (twin Q)": (_sac_critic_update, U),
        "actor update": (_sac_actor_update, U),
        "temperature update": (_sac_temperature_update, U),
        "target update": (_sac_target_update, U),
        "ablation: critic update, one Q": (_sac_single_critic_update, U),
        "ablation: actor update, no entropy": (partial(_sac_actor_update, entropy=False), U),
        "whole update (sample+critic+actor+alpha+target)": (_sac_gradient_update, U),
        "WHOLE STEP": (_sac_whole_step, 1),
    }
    return {name: (partial(fn, p), calls) for name, (fn, calls) in phases.items()}


def sac_inputs(cfg, env, state, keys) -> dict:
    """The phases' inputs that are not the seeds' state: the one-Q ablation's (state, its
    critic's parameters, their Adam state), [seeds, ...]."""
    import jax
    import jax.numpy as jnp

    from rlbench.algos import sac_learner
    from rlbench.parallel import over_seeds

    single = _single_q(cfg)

    def single_init(k):
        online = single.init(k, jnp.zeros(env.observation_size), jnp.zeros(env.action_size))
        params = {"online": online, "target": online}
        return params, sac_learner.optimizer(cfg).init(params)

    params, opt = jax.jit(over_seeds(single_init))(keys)
    return {"ablation: critic update, one Q": (state, params, opt)}


def sac_answers(get: dict) -> dict:
    """The study's four reasons for SAC's cost, each in ms per environment step."""
    return {
        "replay buffer (insert + sample)": get["buffer insert"] + get["buffer sample"],
        "twin critics (twin minus one Q)": get["critic update (twin Q)"]
        - get["ablation: critic update, one Q"],
        "temperature tuning": get["temperature update"],
        "entropy objective's gradients (actor with minus without)": get["actor update"]
        - get["ablation: actor update, no entropy"],
    }


def ppo_phases(cfg, env) -> dict:
    import jax

    from rlbench.algos import ppo

    sp = ppo.spec(cfg, env.action_size)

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
        state, traj = ppo.rollout(sp, env, state)
        return state, acc + traj.reward.sum()

    def advantages(state_traj, acc):
        state, traj = state_traj
        nv = ppo.bootstrap_values(sp, state, traj)
        adv, tgt = ppo.advantages_and_targets(cfg, traj, nv + acc * 0)
        return (state, traj), acc + adv.mean() + tgt.mean()

    def update_epochs(state_batch, acc):
        state, batch = state_batch
        state, diag = ppo.learn(sp, state, batch)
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


def ppo_inputs(cfg, env, state, keys) -> dict:
    """The advantage phase's (state, rollout [T, E, ...]) and the learning phase's (state, flat
    batch), [seeds, ...] (the batch's advantages and targets are stand-ins: the rewards; their
    values do not change the cost)."""
    import jax

    from rlbench.algos import ppo
    from rlbench.parallel import over_seeds

    sp = ppo.spec(cfg, env.action_size)

    def one(s):
        traj = ppo.rollout(sp, env, s)[1]
        return traj, ppo.flat_batch(cfg, traj, traj.reward, traj.reward)

    traj, batch = jax.jit(over_seeds(one))(state)
    return {"advantages": (state, traj), "update epochs": (state, batch)}


@dataclass(frozen=True)
class PhaseTable:
    """How one algorithm module's training step is taken apart: its phases (``(cfg, env) ->
    {name: (step, calls per vectorised env step)}``, a ``WHOLE STEP`` among them), the inputs of
    the phases that do not start from the seeds' state, the phases whose sum is the step, the
    phase that is the environment's ceiling (its steps alone, at training's batch), and the
    study's questions answered from the phases' ms per step."""

    phases: object
    inputs: object
    parts: tuple
    ceiling: str
    answers: object = None


SAC_TABLE = PhaseTable(
    sac_phases,
    sac_inputs,
    (
        "env step",
        "acting (policy sample)",
        "buffer insert",
        "buffer sample",
        "critic update (twin Q)",
        "actor update",
        "temperature update",
        "target update",
    ),
    "env step",
    sac_answers,
)
PPO_TABLE = PhaseTable(
    ppo_phases,
    ppo_inputs,
    ("rollout", "advantages", "update epochs"),
    "env steps alone (inside rollout)",
)
# by the module an algorithm is registered with (both PPO variants are rlbench.algos.ppo)
TABLES = {"rlbench.algos.sac": SAC_TABLE, "rlbench.algos.ppo": PPO_TABLE}


def phase_table(algo: str) -> PhaseTable:
    """The phase table of the registered algorithm ``algo``, or a one-line error."""
    from rlbench.algos import module_for

    name = module_for(algo).__name__
    if name not in TABLES:
        raise SystemExit(
            f"profile.py: algo={algo} ({name}) has no phase table; tables exist for {sorted(TABLES)}"
        )
    return TABLES[name]


def build_programs(label: str, seeds: int, reps: dict, extra: list[str] = ()):
    """(phase table, config, [(phase, calls per step, reps, jitted, input)]) for one preset;
    ``extra``: hydra overrides applied after the preset's (``--overrides``)."""
    import jax
    import jax.numpy as jnp

    from rlbench import envs
    from rlbench.algos import module_for
    from rlbench.parallel import over_seeds, seed_keys

    run_cfg, cfg = compose([*PRESETS[label], *extra, f"seeds={seeds}"])
    table = phase_table(run_cfg.algo)
    env = envs.from_config(run_cfg.env)
    mod = module_for(run_cfg.algo)
    keys = seed_keys(0, seeds)
    state0 = jax.jit(over_seeds(lambda k: mod.init(cfg, env, k)))(keys)
    phases = table.phases(cfg, env)
    inputs = {name: state0 for name in phases} | table.inputs(cfg, env, state0, keys)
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
    return table, cfg, programs


def measure(label, seeds, reps, repeats, workers, extra=()) -> list[dict]:
    import jax

    table, cfg, programs = build_programs(label, seeds, reps, extra)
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
    parts = sum(r["ms_per_step"] for r in rows if r["phase"] in table.parts)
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
            "share_of_step": get[table.ceiling] / whole,
        }
    )
    if table.answers is not None:
        answers = table.answers(get)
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
    p.add_argument("--presets", default="sac_study,sac_brax_form,ppo_study_x32,ppo_tuned")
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
