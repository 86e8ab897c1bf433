"""PPO and SAC on the point-mass probe: seeds batch exactly, runs repeat exactly, and they learn."""

import dataclasses
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from rlbench import training
from rlbench.algos import ppo, sac
from rlbench.algos.ppo import PPOConfig
from rlbench.algos.sac import SACConfig
from rlbench.algos.sac import learner as sac_learner
from rlbench.core.parallel import over_seeds, seed_keys
from rlbench.envs import TrainEnv
from rlbench.envs.probe import PointMass

# one worker trains each case once for all the tests that read it (pytest -n 2 --dist loadgroup)
pytestmark = pytest.mark.xdist_group("algos")

ENV = TrainEnv(PointMass(), episode_length=50)

PPO_CFG = PPOConfig(
    total_steps=16_000,
    num_envs=4,
    rollout_steps=100,
    num_minibatches=4,
    num_epochs=4,
    learning_rate=1e-3,
    eval_every=5,
    eval_episodes=4,
)
SAC_CFG = SACConfig(
    total_steps=5_000,
    num_envs=2,
    batch_size=64,
    buffer_size=10_000,
    warmup_steps=500,
    log_every=250,
    eval_every=4,
    eval_episodes=4,
    actor_hidden=(32, 32),
    critic_hidden=(32, 32),
    learning_rate=1e-3,
)

CASES = {
    "ppo": (ppo, PPO_CFG),
    "ppo_base": (ppo, PPOConfig(**{**PPO_CFG.__dict__, "variant": "base", "num_minibatches": 1})),
    "sac": (sac, SAC_CFG),
}


@pytest.fixture(scope="module", params=list(CASES))
def trained(request):
    mod, cfg = CASES[request.param]
    train = training.make_train(mod, cfg, ENV)
    keys = seed_keys(0, 3)
    batched = jax.jit(over_seeds(train))(keys)
    return request.param, train, keys, batched


def test_vmap_matches_single_seed_runs(trained):
    name, train, keys, (_, metrics) = trained
    # A vmapped matmul may sum in another order than the unbatched one: last-bit float32
    # differences. PPO's few updates keep them below 2e-5. SAC's ~4500 feedback-coupled updates
    # amplify them (measured up to 3e-3 on losses by the end), so SAC is held to 1e-5 on its first
    # learning iteration, before any amplification, and to 1e-2 after. A real coupling between
    # seeds (a shared buffer, a shared key) errs by O(1) from the first update.
    single = jax.jit(train)
    first_learning = CASES[name][1].warmup_iterations if name == "sac" else None
    for i in range(keys.shape[0]):
        _, m_i = single(keys[i])
        np.testing.assert_array_equal(metrics["env_steps"][i], m_i["env_steps"])
        for k in (
            "return_mean",
            "policy_loss",
            "value_loss",
            "critic_loss",
            "q_mean",
            "eval_return",
        ):
            if k not in m_i:
                continue
            a, b = np.asarray(metrics[k][i]), np.asarray(m_i[k])
            if first_learning is None:
                np.testing.assert_allclose(a, b, rtol=2e-5, atol=1e-6, err_msg=f"{k} seed {i}")
            else:
                sl = slice(None, first_learning + 1)
                np.testing.assert_allclose(a[sl], b[sl], rtol=1e-5, atol=1e-6, err_msg=k)
                np.testing.assert_allclose(a, b, rtol=1e-2, atol=1e-3, err_msg=f"{k} seed {i}")


def test_same_key_same_metrics(trained):
    _, train, keys, (_, metrics) = trained
    _, again = jax.jit(over_seeds(train))(keys)
    for k in metrics:
        np.testing.assert_array_equal(np.asarray(metrics[k]), np.asarray(again[k]), err_msg=k)


def test_seeds_differ(trained):
    _, _, _, (_, metrics) = trained
    r = np.asarray(metrics["return_mean"])
    assert not np.allclose(r[0], r[1], equal_nan=True)


def test_learns_on_probe_task(trained):
    name, _, _, (_, m) = trained
    r = np.asarray(m["return_mean"])
    first = np.nanmean(r[:, :2])
    last = np.nanmean(r[:, -3:])
    # random behaviour scores ~20 of a possible 50 here; a learned policy holds ~48
    assert last > first + 10, (name, first, last)
    assert np.nanmean(np.asarray(m["eval_return"])[:, -1]) > 40, name


def test_metrics_have_seed_and_iteration_axes(trained):
    name, _, keys, (_, m) = trained
    cfg = CASES[name][1]
    for k, v in m.items():
        assert v.shape == (keys.shape[0], cfg.num_iterations), k
    steps = np.asarray(m["env_steps"])[0]
    np.testing.assert_array_equal(np.diff(steps), cfg.steps_per_iteration)
    assert not np.asarray(m["diverged"]).any()


def test_one_diverging_seed_leaves_the_others_bit_identical():
    chunk = jax.jit(over_seeds(training.make_chunk(ppo, PPO_CFG, ENV, 4)))
    init = jax.jit(over_seeds(lambda k: ppo.init(PPO_CFG, ENV, k)))
    state = init(seed_keys(0, 3))
    _, clean = chunk(state, 0)
    poisoned_params = jax.tree.map(lambda x: x.at[1].set(np.nan), state.params)
    _, dirty = chunk(state.replace(params=poisoned_params), 0)
    assert (
        np.asarray(dirty["diverged"])[1].all() and not np.asarray(dirty["diverged"])[[0, 2]].any()
    )
    for k in clean:
        np.testing.assert_array_equal(
            np.asarray(clean[k])[[0, 2]], np.asarray(dirty[k])[[0, 2]], err_msg=k
        )


def test_sac_warm_up_acts_uniformly_without_learning_then_follows_the_policy():
    """Warm-up stores uniform random actions whatever the policy and updates nothing; the first
    learning iteration acts with the policy and updates it (a policy saturated at +1 tells the
    two apart)."""
    cfg, a = SAC_CFG, ENV.action_size
    state = sac.init(cfg, ENV, jax.random.PRNGKey(3))

    def saturated(x):  # a policy whose every action is tanh(5) ~ 0.9999
        if x.shape == (2 * a,):
            return jnp.concatenate([jnp.full(a, 5.0), jnp.full(a, -10.0)])
        return jnp.zeros_like(x)

    learner = state.learner.replace(
        actor_params=jax.tree.map(saturated, state.learner.actor_params)
    )
    state = state.replace(learner=learner)
    update = jax.jit(partial(sac.update, cfg, ENV))
    n = cfg.env_steps_per_iter_per_env
    warm, m = update(state, 0)
    assert cfg.warmup_iterations >= 1 and np.isnan(m["critic_loss"])
    for k in ("actor_params", "critic_params", "log_alpha"):
        for before, after in zip(
            jax.tree.leaves(getattr(state.learner, k)),
            jax.tree.leaves(getattr(warm.learner, k)),
            strict=True,
        ):
            np.testing.assert_array_equal(before, after, err_msg=k)
    acts = np.asarray(warm.buffer.data["action"][:n])
    assert acts.min() < -0.9 and acts.max() > 0.9 and abs(acts.std() - 3**-0.5) < 0.05

    learned, m = update(warm, cfg.warmup_iterations)
    assert np.isfinite(m["critic_loss"])
    assert not all(
        np.array_equal(x, y)
        for x, y in zip(
            jax.tree.leaves(learned.learner.actor_params),
            jax.tree.leaves(warm.learner.actor_params),
            strict=True,
        )
    )
    first = np.asarray(learned.buffer.data["action"][n])
    assert first.min() > 0.99


def test_sac_iteration_traces_the_physics_once():
    """Warm-up and learning are one program body: the environment's step is traced once per
    iteration, not once per branch (a cond between two bodies held two copies of the MJX step,
    each a large share of the compile)."""

    class Counting(PointMass):
        traced = 0

        def step(self, state, action):
            Counting.traced += 1
            return super().step(state, action)

    env = TrainEnv(Counting(), episode_length=50)
    state = sac.init(SAC_CFG, env, jax.random.PRNGKey(0))
    Counting.traced = 0
    jax.make_jaxpr(partial(sac.update, SAC_CFG, env))(state, 0)
    assert Counting.traced == 1


def test_sac_keeps_the_learner_only_where_learning():
    """keep_if takes the learner and its key from the updated pair when learning and the old
    pair otherwise, leaf by leaf."""
    old = sac.init(SAC_CFG, ENV, jax.random.PRNGKey(1))
    bumped = jax.tree.map(lambda x: x + 1 if jnp.issubdtype(x.dtype, jnp.floating) else x, old)
    new = (bumped.learner, jax.random.PRNGKey(2))
    for learning, want in ((True, new), (False, (old.learner, old.key))):
        got = sac.keep_if(jnp.asarray(learning), new, (old.learner, old.key))
        for g, w in zip(jax.tree.leaves(got), jax.tree.leaves(want), strict=True):
            np.testing.assert_array_equal(g, w)


@pytest.mark.parametrize("alpha_lr", [None, 1e-2])
def test_sac_temperature_steps_at_its_own_learning_rate(alpha_lr):
    """Adam's first step is learning_rate x sign(gradient) (m / sqrt(v) = +-1), so one update
    moves log alpha by exactly the temperature's step size and no weight by more than the
    networks' (1e-3 here); alpha_learning_rate null keeps the networks' for the temperature."""
    from dataclasses import replace

    cfg = replace(SAC_CFG, alpha_learning_rate=alpha_lr)
    state = sac.init(cfg, ENV, jax.random.PRNGKey(5))
    warm, _ = jax.jit(partial(sac.update, cfg, ENV))(state, 0)  # fills the buffer, no update
    step_fn = partial(sac.gradient_update, sac_learner.spec(cfg, ENV.action_size), warm.buffer)
    (after, _), _ = jax.jit(step_fn)((warm.learner, warm.key))
    step = abs(float(after.log_alpha - warm.learner.log_alpha))
    np.testing.assert_allclose(step, alpha_lr or cfg.learning_rate, rtol=1e-3)
    moved = max(
        float(np.max(np.abs(x - y)))
        for x, y in zip(
            jax.tree.leaves(after.actor_params),
            jax.tree.leaves(warm.learner.actor_params),
            strict=True,
        )
    )
    assert moved <= cfg.learning_rate * (1 + 1e-3)


def test_sac_update_is_its_three_steps_and_the_target_update():
    """gradient_update is exactly critic_step, actor_step and temperature_step in turn on one
    minibatch, then the Polyak target update: the pieces the profiler times are the update."""
    from rlbench.core import ops
    from rlbench.core.buffer import sample

    state = sac.init(SAC_CFG, ENV, jax.random.PRNGKey(7))
    warm, _ = jax.jit(partial(sac.update, SAC_CFG, ENV))(state, 0)
    sp = sac_learner.spec(SAC_CFG, ENV.action_size)

    def by_hand(learner, key):
        key, sample_key, critic_key, actor_key = jax.random.split(key, 4)
        batch = sample(warm.buffer, sample_key, SAC_CFG.batch_size)
        learner, _ = sac_learner.critic_step(sp, learner, batch, critic_key)
        learner, log_prob, _ = sac_learner.actor_step(sp, learner, batch["obs"], actor_key)
        learner, _ = sac_learner.temperature_step(sp, learner, log_prob)
        target = ops.soft_update(learner.target_critic_params, learner.critic_params, SAC_CFG.tau)
        return learner.replace(target_critic_params=target), key

    want = jax.jit(by_hand)(warm.learner, warm.key)
    got, _ = jax.jit(partial(sac.gradient_update, sp, warm.buffer))((warm.learner, warm.key))
    for g, w in zip(jax.tree.leaves(got), jax.tree.leaves(want), strict=True):
        np.testing.assert_array_equal(g, w)


@pytest.mark.parametrize("noise", [False, True], ids=["keys", "noise drawn ahead"])
def test_the_shared_actor_pass_is_the_same_update(noise):
    """algo.shared_actor_pass=true: one actor forward over [next_obs; obs] and the actor's
    gradient pulled back through it give the update the two separate passes give (the same
    arithmetic in other batch shapes: float32 rounding apart), for keys and for noise drawn
    ahead; and ten updates in a row stay together."""
    from rlbench.core.buffer import sample

    state = sac.init(SAC_CFG, ENV, jax.random.PRNGKey(7))
    warm, _ = jax.jit(partial(sac.update, SAC_CFG, ENV))(state, 0)
    shared_cfg = dataclasses.replace(SAC_CFG, shared_actor_pass=True)
    sp, shared = (sac_learner.spec(c, ENV.action_size) for c in (SAC_CFG, shared_cfg))

    def updates(spec, learner, key):
        def one(learner, k):
            sample_key, critic_key, actor_key = jax.random.split(k, 3)
            batch = sample(warm.buffer, sample_key, SAC_CFG.batch_size)
            if noise:
                eps = jax.random.normal(critic_key, (2, SAC_CFG.batch_size, ENV.action_size))
                critic_key, actor_key = sac_learner.Noise(eps[0]), sac_learner.Noise(eps[1])
            return sac_learner.learn(spec, learner, batch, critic_key, actor_key)

        return jax.lax.scan(one, learner, jax.random.split(key, 10))

    want, want_m = jax.jit(partial(updates, sp))(warm.learner, warm.key)
    got, got_m = jax.jit(partial(updates, shared))(warm.learner, warm.key)
    assert set(got_m) == set(want_m)
    for k in want_m:
        np.testing.assert_allclose(got_m[k], want_m[k], rtol=1e-4, atol=1e-5, err_msg=k)
    for g, w in zip(jax.tree.leaves(got), jax.tree.leaves(want), strict=True):
        np.testing.assert_allclose(g, w, rtol=1e-4, atol=1e-5)
    # and the option changes the update at all: a learner that skipped the actor's step differs
    moved = jax.tree.leaves(want.actor_params)[0] - jax.tree.leaves(warm.learner.actor_params)[0]
    assert np.abs(moved).max() > 1e-4


def test_memory_estimates_count_the_state_as_eval_shape_sees_it(monkeypatch, tmp_path):
    """A seed's bytes are its state's (the replay buffer dominates SAC's: 1M transitions of
    2 obs + action + reward + done as float32) plus working arrays; a run that would not fit
    is refused before anything is allocated, naming how many seeds would."""
    from rlbench import envs
    from rlbench.config import ConfigError, EnvConfig, RunConfig
    from rlbench.core import parallel
    from rlbench.training import programs

    probe = TrainEnv(PointMass(), 50)
    study = SACConfig()  # buffer 1M, batch 256, 256-256 networks
    need = sac.memory_bytes(study, probe)
    assert 28e6 <= need < 28e6 * 1.2
    cheetah = envs.TrainEnv(envs.make("halfcheetah"), 1000)
    assert 5 * sac.memory_bytes(study, cheetah) < 80e9 / 10  # 5 seeds x 1M fit an 80 GB card
    tuned = dataclasses.replace(PPO_CFG, num_envs=2048, rollout_steps=16, total_steps=65536)
    assert ppo.memory_bytes(tuned, cheetah) > 2048 * 16 * 17 * 4 * 3  # rollouts held 3 times

    monkeypatch.setattr(parallel, "device_memory_bytes", lambda: 2**30)
    run_cfg = RunConfig(algo="sac", seeds=64, env=EnvConfig(name="pointmass", episode_length=50))
    with pytest.raises(ConfigError, match=r"seeds=64 needs about .* at most \d+ seeds per device"):
        programs.check_memory(run_cfg, sac, study, probe, 1)
    programs.check_memory(dataclasses.replace(run_cfg, seeds=2), sac, study, probe, 1)


def test_reward_normalisation_against_a_numpy_loop():
    """normalize_reward follows SB3's VecNormalize step by step: each environment's discounted
    return folds in the reward, the running variance (count 1e-4, mean 0, var 1 to start) folds in
    the batch of returns, the reward is divided by its std and clipped, and returns restart
    where an episode ended."""
    rng = np.random.default_rng(0)
    T, E, gamma = 40, 3, 0.98
    rewards = rng.normal(2.0, 3.0, (T, E))
    rewards[0] = 500.0  # the same in every environment: little variance yet, so it is clipped
    dones = rng.random((T, E)) < 0.1

    count, mean, var, ret = 1e-4, 0.0, 1.0, np.zeros(E)
    want = []
    for t in range(T):
        ret = ret * gamma + rewards[t]
        b_mean, b_var, b_count = ret.mean(), ret.var(), E
        delta, total = b_mean - mean, count + E
        m2 = var * count + b_var * b_count + delta**2 * count * b_count / total
        mean, var, count = mean + delta * b_count / total, m2 / total, total
        want.append(np.clip(rewards[t] / np.sqrt(var + 1e-8), -10, 10))
        ret[dones[t]] = 0.0

    from rlbench.core.normalize import init_stats

    stats, disc, got = init_stats(1), jnp.zeros(E), []
    for t in range(T):
        r, stats, disc = ppo.normalize_reward(
            gamma, stats, disc, jnp.asarray(rewards[t], jnp.float32), jnp.asarray(dones[t])
        )
        got.append(r)
    np.testing.assert_allclose(np.stack(got), np.stack(want), rtol=2e-5, atol=1e-5)
    assert np.abs(np.stack(got)).max() == 10.0  # the spike was clipped


def test_ppo_with_reward_normalisation_reports_raw_returns_and_learns():
    """With normalize_reward the learner sees scaled rewards, the metrics and evaluations stay
    in the environment's own units (the same episodes as without it at the first iteration,
    before any update differs), and the point mass still improves."""
    cfg = dataclasses.replace(PPO_CFG, normalize_reward=True)
    keys = jax.random.split(jax.random.PRNGKey(0), 2)
    _, m_n = jax.jit(jax.vmap(training.make_train(ppo, cfg, ENV)))(keys)

    def first_iteration(key):  # train's first iteration without normalisation, nothing more
        return ppo.update(PPO_CFG, ENV, ppo.init(PPO_CFG, ENV, key), 0)[1]["return_mean"]

    np.testing.assert_array_equal(
        m_n["return_mean"][:, 0], jax.jit(jax.vmap(first_iteration))(keys)
    )
    r = np.asarray(m_n["return_mean"])
    first, last = np.nanmean(r[:, :2]), np.nanmean(r[:, -3:])
    assert last > first + 10, (first, last)  # as test_learns_on_probe_task
    assert np.nanmean(np.asarray(m_n["eval_return"])[:, -1]) > 40


def test_advantages_are_normalised_over_each_minibatch_or_over_the_whole_rollout():
    """advantage_norm_over=batch normalises a rollout's [T, E] advantages once, and the loss then
    leaves a minibatch's as they are; the default normalises each minibatch in the loss."""
    env = TrainEnv(PointMass(), 50)
    per_mb = PPOConfig(total_steps=64, num_envs=4, rollout_steps=16, num_minibatches=4)
    per_batch = dataclasses.replace(per_mb, advantage_norm_over="batch")
    off = dataclasses.replace(per_mb, normalize_advantages=False)
    adv = 3.0 + 2.0 * jax.random.normal(jax.random.key(1), (16, 4))
    np.testing.assert_array_equal(ppo.batch_advantages(per_mb, adv), adv)
    np.testing.assert_array_equal(ppo.batch_advantages(off, adv), adv)
    whole = np.asarray(ppo.batch_advantages(per_batch, adv))
    assert abs(whole.mean()) < 1e-6 and abs(whole.std() - 1.0) < 1e-4

    state = jax.jit(partial(ppo.init, per_mb, env))(jax.random.key(0))
    n = 16
    keys = jax.random.split(jax.random.key(2), 3)
    mb = {
        "obs": jax.random.normal(keys[0], (n, env.observation_size)),
        "action": jax.random.normal(keys[1], (n, env.action_size)),
        "log_prob": jnp.zeros(n) - 2.0,
        "advantage": 5.0 + jax.random.normal(keys[2], (n,)),
        "target": jnp.ones(n),
    }
    jitted = jax.jit(ppo.loss, static_argnums=0)
    loss = lambda cfg, b: float(jitted(ppo.spec(cfg, env.action_size), state.params, b, None)[0])
    normalised = {**mb, "advantage": (mb["advantage"] - mb["advantage"].mean())}
    normalised["advantage"] = normalised["advantage"] / (mb["advantage"].std() + 1e-8)
    assert loss(per_batch, mb) == loss(off, mb)  # no second normalisation in the loss
    np.testing.assert_allclose(loss(per_mb, mb), loss(off, normalised), rtol=1e-5)
    assert abs(loss(per_mb, mb) - loss(off, mb)) > 1e-3
    with pytest.raises(Exception, match="advantage_norm_over"):
        dataclasses.replace(per_mb, advantage_norm_over="epoch")


def test_staggered_starts_spread_the_first_truncations_and_keep_the_resets():
    """stagger_starts draws each environment's step counter in 0 .. limit - 1: its first episode
    is truncated after limit - counter steps, and the reset states are a plain run's."""
    limit = 20
    env = TrainEnv(PointMass(), limit)
    plain = PPOConfig(total_steps=8 * 25, num_envs=8, rollout_steps=25, num_minibatches=1)
    staggered = dataclasses.replace(plain, stagger_starts=True)
    a = jax.jit(partial(ppo.init, plain, env))(jax.random.key(3))
    b = jax.jit(partial(ppo.init, staggered, env))(jax.random.key(3))
    np.testing.assert_array_equal(a.env_state.obs, b.env_state.obs)
    assert not np.asarray(a.env_state.episode_length).any()
    start = np.asarray(b.env_state.episode_length)
    assert ((0 <= start) & (start < limit)).all() and len(set(start.tolist())) > 1
    _, traj = jax.jit(partial(ppo.rollout, ppo.spec(staggered, env.action_size), env))(b)
    truncated = np.asarray(traj.truncated)  # [T, E]
    for e in range(plain.num_envs):
        assert np.nonzero(truncated[:, e])[0][0] == limit - start[e] - 1


def test_sac_with_three_step_returns_learns_the_probe_task():
    """algo.n_step=3 (n-step targets from the buffer's episode ends; tests/test_buffer.py checks
    the transitions against a loop) trains the probe task as the one-step SAC does, and keeps
    the one-step program's metrics and shapes."""
    cfg = dataclasses.replace(SAC_CFG, n_step=3)
    train = training.make_train(sac, cfg, ENV)
    _, m = jax.jit(over_seeds(train))(seed_keys(0, 2))
    r = np.asarray(m["return_mean"])
    assert np.nanmean(r[:, -3:]) > np.nanmean(r[:, :2]) + 10
    assert np.nanmean(np.asarray(m["eval_return"])[:, -1]) > 40
    assert not np.asarray(m["diverged"]).any()


def test_sac_normalize_obs_standardises_what_it_acts_on_and_learns_from():
    """With normalize_obs the running statistics are those of every observation acted on (the
    buffer's obs rows, which hold exactly them), each minibatch reaches the learner standardised
    by them, and the policy file carries them so that acting outside training uses them too.
    Off, the state and the policy file are as they always were (no statistics)."""
    from dataclasses import replace

    from rlbench.core.normalize import apply_stats

    cfg = replace(SAC_CFG, normalize_obs=True)
    state = sac.init(cfg, ENV, jax.random.PRNGKey(3))
    state, _ = jax.jit(partial(sac.update, cfg, ENV))(state, 0)  # warm-up: buffer rows only
    rows = np.asarray(state.buffer.data["obs"][: int(state.buffer.size)]).reshape(
        -1, ENV.observation_size
    )
    stats = state.obs_stats
    np.testing.assert_allclose(float(stats.count), rows.shape[0] + 1e-4, rtol=1e-6)
    np.testing.assert_allclose(stats.mean, rows.mean(0), rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(stats.var, rows.var(0), rtol=1e-3, atol=1e-6)

    key = jax.random.PRNGKey(4)
    raw = sac.draw(cfg, state.buffer, key, 16)
    std = sac.draw(cfg, state.buffer, key, 16, stats)
    for k in ("obs", "next_obs"):
        want = np.clip((raw[k] - stats.mean) / np.sqrt(stats.var + 1e-8), -10, 10)
        np.testing.assert_allclose(std[k], want, rtol=1e-5, atol=1e-6)
    np.testing.assert_array_equal(std["action"], raw["action"])

    policy = sac.policy_of(state)
    assert set(policy) == {"actor", "obs_stats"}
    obs = jnp.asarray(rows[:5])
    mean, _ = sac_learner.spec(cfg, ENV.action_size).actor.apply(
        policy["actor"], apply_stats(stats, obs)
    )
    np.testing.assert_allclose(
        sac.act_policy(cfg, ENV.action_size, policy, obs), np.tanh(mean), rtol=1e-6
    )

    plain = sac.init(SAC_CFG, ENV, jax.random.PRNGKey(3))
    assert plain.obs_stats is None and set(sac.policy_of(plain)) == {"actor"}
    same_leaves = len(jax.tree.leaves(plain)) == len(jax.tree.leaves(state)) - 3
    assert same_leaves  # the three statistics' leaves are all that normalisation adds


@pytest.mark.parametrize("name", ["TF32_TF32_F32_X3", "BF16_BF16_F32_X3"])
def test_update_precision_sets_the_algorithm_of_every_update_dot_and_of_no_other(name):
    """algo.update_precision reaches every dot of the gradient updates, their gradients' dots
    included, in the program a GPU compiles (exported for CUDA here, on the CPU), and no dot
    outside them: the acting policy's forward pass keeps the process's precision. A CPU run
    that asks for a tensor-core algorithm is refused in one line before anything is traced."""
    from jax import export

    from rlbench.config import ConfigError, EnvConfig, RunConfig
    from rlbench.training import programs

    cfg = dataclasses.replace(SAC_CFG, update_precision=name)
    state = jax.eval_shape(partial(sac.init, cfg, ENV), jax.random.PRNGKey(0))

    def dots(fn):
        text = export.export(jax.jit(fn), platforms=["cuda"])(state).mlir_module()
        return [line for line in text.splitlines() if "stablehlo.dot_general" in line]

    sp = sac_learner.spec(cfg, ENV.action_size)
    found = dots(lambda s: sac.updates(sp, s))
    # the critic, actor and temperature steps: forward and backward dots of both networks
    assert len(found) >= 3 * (len(cfg.actor_hidden) + 1)
    kind = f"lhs_precision_type = {name[:4].lower()}"
    assert all(kind in d and "num_primitive_operations = 3" in d for d in found), found[0]
    plain = sac_learner.spec(SAC_CFG, ENV.action_size)
    assert not any("algorithm" in d for d in dots(lambda s: sac.updates(plain, s)))
    acting = dots(lambda s: sac.env_step(sp, ENV, s, False)[0])
    assert acting and not any("algorithm" in d for d in acting)

    run_cfg = RunConfig(algo="sac", seeds=1, env=EnvConfig(name="pointmass"))
    with pytest.raises(ConfigError, match=f"algo.update_precision={name} needs a GPU"):
        programs.prepare(run_cfg, cfg)
