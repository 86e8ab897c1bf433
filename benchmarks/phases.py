"""The phases ``benchmarks/profile.py`` times, each the algorithm's own public function at a
preset's shapes: SAC's (environment step, acting, buffer insert and sample, critic, actor,
temperature and target updates, the whole update, and the two ablations: one Q network, no
entropy term) and PPO's (rollout, advantages, update epochs), with their inputs and the phase
table each algorithm module is profiled by (``phase_table``)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial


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
    from rlbench.algos.sac import learner as sac_learner

    state, k = _keyed(state)
    a, lp = sac_learner.sample_action(
        p.sp.actor, state.learner.actor_params, state.env_state.obs, k
    )
    return state, acc + a.sum() + lp.sum()


def _sac_buffer_insert(p: SacProbe, state, acc):
    """One [E]-row write into the circular replay buffer."""
    import jax.numpy as jnp

    from rlbench.algos import sac
    from rlbench.core.buffer import insert

    ts = state.env_state
    row = sac.transition_row(ts, ts, jnp.zeros((p.cfg.num_envs, p.a_size)) + acc, ts.reward)
    buf = insert(state.buffer, row)
    return state.replace(buffer=buf), acc + buf.position


def _sac_buffer_sample(p: SacProbe, state, acc):
    """One uniform [batch_size] sample of the written rows."""
    from rlbench.core.buffer import sample

    state, k = _keyed(state)
    return state, acc + _acc(sample(state.buffer, k, p.cfg.batch_size))


def _sac_critic_update(p: SacProbe, state, acc):
    """One Adam step of the twin critics on the fixed minibatch (the algorithm's critic_step)."""
    from rlbench.algos.sac import learner as sac_learner

    state, k = _keyed(state)
    learner, m = sac_learner.critic_step(p.sp, state.learner, _batch_of(p, state), k)
    return state.replace(learner=learner), acc + m["critic_loss"]


def _single_q_loss(p: SacProbe, state, params, batch, key):
    """The ablation's soft Bellman loss (scalar) with one Q network and its target copy: the
    algorithm's own target (``sac_learner.soft_target``) of one critic instead of two."""
    import jax
    import jax.numpy as jnp

    from rlbench.algos.sac import learner as sac_learner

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

    from rlbench.algos.sac import learner as sac_learner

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
    from rlbench.algos.sac import learner as sac_learner

    lp = _batch_of(p, state)["reward"] + acc * 0
    learner, m = sac_learner.temperature_step(p.sp, state.learner, lp)
    return state.replace(learner=learner), acc + m["alpha"]


def _sac_target_update(p: SacProbe, state, acc):
    """One Polyak update of the target critics (the algorithm's target_step)."""
    from rlbench.algos.sac import learner as sac_learner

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
    from rlbench.core.networks import TwinQ

    return TwinQ(cfg.critic_hidden, cfg.activation, num=1, layer_norm=cfg.critic_layer_norm)


def sac_phases(cfg, env) -> dict:
    """name -> (one-seed step (state, acc) -> (state, acc), calls of it per vectorised env step)."""
    from rlbench.algos.sac import learner as sac_learner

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

    from rlbench.algos.sac import learner as sac_learner
    from rlbench.core.parallel import over_seeds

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
    from rlbench.core.parallel import over_seeds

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
