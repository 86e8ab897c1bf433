"""The MJX environments against Gymnasium's own Hopper-v4 and HalfCheetah-v4."""

import contextlib

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from rlbench import envs

gym = pytest.importorskip("gymnasium")

# Parity runs in float64 on both sides. MJX and CPU MuJoCo both solve contacts with Newton's method
# stopped at the model's tolerance (1e-8), so single steps agree to ~1e-12; HalfCheetah's contacts are
# chaotic and amplify that about tenfold every ~5 steps, reaching ~1e-7 at step 50 (measured: 1.6e-7).
# 1e-5 absolute over 50 steps leaves two orders of margin and still catches any wrong reward weight,
# frame skip, observation slot or noise scale (those err by >= 1e-3 from the first step).
PARITY_STEPS = 50
PARITY_ATOL = 1e-5


@pytest.fixture
def x64():
    jax.config.update("jax_enable_x64", True)
    yield
    jax.config.update("jax_enable_x64", False)


# The solver cap (4 Newton, 8 line-search iterations; docs/environments.md) is 3-5x faster on a GPU; it
# must keep the same parity, or it changes the physics.
SOLVERS = {"default": (None, None), "4x8": (4, 8)}


# the cap on HalfCheetah, whose contacts are the hardest to match; Hopper and Walker2d with the
# model files' solver
PARITY_CASES = [
    # one worker, after which the Hopper tests below load its compiled float64 step from the
    # session's persistent compilation cache instead of compiling the same program again
    pytest.param("hopper", "default", marks=pytest.mark.xdist_group("hopper_step")),
    ("halfcheetah", "default"),
    ("halfcheetah", "4x8"),
    ("walker2d", "default"),
]


@pytest.mark.parametrize("name,solver", PARITY_CASES)
def test_parity_with_gymnasium(name, solver, x64):
    iterations, ls_iterations = SOLVERS[solver]
    env = envs.make(name, "gymnasium", iterations, ls_iterations)
    if iterations is not None:  # the cap really reaches the compiled model
        assert (env.sys.opt.iterations, env.sys.opt.ls_iterations) == (iterations, ls_iterations)
    ref = gym.make(envs.GYMNASIUM_IDS[name])
    assert ref.spec.max_episode_steps == 1000
    g = ref.unwrapped
    assert g.frame_skip == env.spec.frame_skip and np.isclose(g.dt, env.dt)
    g.reset(seed=3)
    # jitted: run op by op, MJX's forward pass compiles hundreds of small programs (~45 s)
    state = jax.jit(env.reset_to)(jnp.asarray(g.data.qpos), jnp.asarray(g.data.qvel))
    np.testing.assert_allclose(state.obs, g._get_obs(), atol=1e-12)
    assert state.obs.shape == g.observation_space.shape
    step = jax.jit(env.step)
    rng = np.random.default_rng(7)
    for t in range(PARITY_STEPS):
        # Hopper and Walker2d fall within ~25 steps under full-range random torques; smaller
        # ones keep them up long enough that the healthy and terminated branches are compared.
        scale = 0.3 if name in ("hopper", "walker2d") else 1.0
        action = rng.uniform(-scale, scale, env.action_size)
        obs, reward, terminated, truncated, info = g.step(action)
        state = step(state, jnp.asarray(action))
        np.testing.assert_allclose(state.obs, obs, atol=PARITY_ATOL, err_msg=f"step {t}")
        np.testing.assert_allclose(state.reward, reward, atol=PARITY_ATOL, err_msg=f"step {t}")
        np.testing.assert_allclose(state.metrics["x_velocity"], info["x_velocity"], atol=1e-4)
        assert bool(state.done) == terminated, f"step {t}"
        assert not truncated
        if terminated:
            break


@pytest.fixture
def hopper(x64):
    """Hopper's reset_to and step, jitted in float64 exactly as the parity test jits them: the
    same programs, so the persistent compilation cache compiles them once for all these tests."""
    env = envs.make("hopper", "gymnasium", None, None)
    return env, jax.jit(env.reset_to), jax.jit(env.step)


def _hopper_state(hopper, qpos_edit=None, qvel_edit=None):
    """The fixture's compiled reset from the model's qpos0 and zero velocity, edited in place."""
    env, reset_to, _ = hopper
    qpos = np.array(env.mj_model.qpos0)
    qvel = np.zeros(env.mj_model.nv)
    if qpos_edit:
        qpos_edit(qpos)
    if qvel_edit:
        qvel_edit(qvel)
    return reset_to(jnp.asarray(qpos), jnp.asarray(qvel))


def _hopper_done_after(hopper, qpos_edit, qvel_edit=None):
    step = hopper[2]
    return float(step(_hopper_state(hopper, qpos_edit, qvel_edit), jnp.zeros(3, jnp.float64)).done)


@pytest.mark.xdist_group("hopper_step")  # after the Hopper parity case, on its worker
def test_hopper_termination_conditions(hopper):
    assert _hopper_done_after(hopper, lambda q: None) == 0.0
    assert _hopper_done_after(hopper, lambda q: q.__setitem__(1, 0.6)) == 1.0  # torso below 0.7

    def tilt(q):
        q[2] = 0.25  # torso angle past 0.2 rad

    assert _hopper_done_after(hopper, tilt) == 1.0

    def fast(v):
        v[3] = 500.0  # a joint velocity outside the healthy state range (-100, 100)

    assert _hopper_done_after(hopper, lambda q: None, fast) == 1.0


def test_the_time_limit_truncates_resets_fresh_and_vmaps_over_leading_axes():
    """One compiled program, vmapped over a [2, 2] batch of environments: the time limit
    (Gymnasium's 1000 steps for every locomotion task, 40 here to keep the scan short; the
    wrapper's logic does not depend on the body, so the probe task stands in for one) cuts each
    episode after that many steps (truncated, not terminated); the next state is a fresh random
    draw, while final_obs holds the transition's real successor. That HalfCheetah itself never
    terminates is checked against Gymnasium in the parity test."""
    from rlbench.config import EnvConfig

    assert EnvConfig(name="halfcheetah").episode_length == 1000
    limit = 40
    env = envs.TrainEnv(envs.make("pointmass"), episode_length=limit)
    keys = jax.random.split(jax.random.key(0), 4).reshape(2, 2)

    def run(key):
        ts0 = env.reset(key)

        def body(ts, _):
            nxt = env.step(ts, jnp.zeros(env.action_size))  # at rest: no termination
            return nxt, (nxt.terminated, nxt.truncated, nxt.done_length, nxt.obs, nxt.final_obs)

        ts, out = jax.lax.scan(body, ts0, None, limit + 1)
        return ts0.obs, ts, out

    first, ts, (term, trunc, done_len, obs, final_obs) = jax.jit(jax.vmap(jax.vmap(run)))(keys)
    assert obs.shape == (2, 2, limit + 1, env.observation_size)
    assert float(term.sum()) == 0.0
    for i in range(2):
        for j in range(2):
            np.testing.assert_array_equal(np.nonzero(np.asarray(trunc[i, j]))[0], [limit - 1])
            assert int(done_len[i, j, limit - 1]) == limit
            assert int(ts.episode_length[i, j]) == 1  # one step into the next episode
            reset = np.asarray(obs[i, j, limit - 1])  # the new episode's first observation
            assert not np.allclose(reset, np.asarray(final_obs[i, j, limit - 1]))
            assert not np.allclose(reset, np.asarray(first[i, j]))  # a fresh draw, not a replay
    assert not np.allclose(np.asarray(first[0, 0]), np.asarray(first[1, 1]))


@pytest.mark.xdist_group("hopper_step")
def test_a_reset_that_runs_only_kinematics_steps_as_a_full_forward_pass_would(hopper):
    """reset_to computes kinematics, not Gymnasium's whole mj_forward: the next step's own
    forward pass recomputes everything else, so from either reset the next states are equal in
    every field, bit for bit (float64, the fixture's compiled step)."""
    from mujoco import mjx

    env, _, step = hopper
    kin = _hopper_state(hopper, lambda q: q.__setitem__(2, 0.05), lambda v: v.__setitem__(3, 1.5))
    full = kin.replace(pipeline_state=jax.jit(mjx.forward)(env.sys, kin.pipeline_state))
    assert not np.array_equal(full.pipeline_state.qacc, kin.pipeline_state.qacc)  # not a no-op
    # the same body positions (to the last bits: two programs, fused differently)
    np.testing.assert_allclose(full.pipeline_state.xpos, kin.pipeline_state.xpos, atol=1e-12)
    action = jnp.asarray([0.4, -0.3, 0.2], jnp.float64)
    for _ in range(3):
        kin, full = step(kin, action), step(full, action)
        for (path, a), b in zip(
            jax.tree_util.tree_leaves_with_path(kin), jax.tree.leaves(full), strict=True
        ):
            np.testing.assert_array_equal(
                np.asarray(a), np.asarray(b), err_msg=jax.tree_util.keystr(path)
            )


@pytest.mark.xdist_group("hopper_step")
def test_info_terms_add_up_to_reward(hopper):
    env, _, step = hopper
    # float64 and not weakly typed (jnp.full(3, 0.5) is): the same compiled step as above
    s = step(_hopper_state(hopper), jnp.full(3, 0.5, jnp.float64))
    m = s.metrics
    np.testing.assert_allclose(
        s.reward, m["forward_reward"] + m["healthy_reward"] - m["ctrl_cost"], rtol=1e-6
    )
    np.testing.assert_allclose(m["ctrl_cost"], 1e-3 * 3 * 0.25, rtol=1e-6)
    for key in envs.INFO_KEYS:
        assert key in m


def test_the_rk4_option_reaches_the_body():
    """env.rk4 picks an RK4 body's step (rlbench/envs/integrator.py, or mjx.step's)."""
    from rlbench.config.checks import ConfigError
    from rlbench.config.records import EnvConfig

    assert envs.from_config(EnvConfig(name="hopper")).env.rk4 == "rolled"
    assert envs.from_config(EnvConfig(name="hopper", rk4="mjx")).env.rk4 == "mjx"
    with pytest.raises(ConfigError, match="env.rk4 must be one of"):
        EnvConfig(rk4="euler")


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="env.name must be one of .*hopper"):
        envs.make("walker")
    with pytest.raises(ValueError, match="env.model must be one of"):
        envs.make("hopper", model="dm_control")
    env = envs.make("hopper")
    with pytest.raises(ValueError, match=r"action must have shape \(3,\)"):
        jax.eval_shape(env.step, jax.eval_shape(env.reset, jax.random.key(0)), jnp.zeros(6))


def test_brax_model_option():
    env = envs.make("halfcheetah", model="brax")
    s = jax.jit(env.step)(jax.jit(env.reset)(jax.random.key(0)), jnp.zeros(6))
    assert s.obs.shape == (17,)
    for key in envs.INFO_KEYS:
        assert key in s.metrics


def _ant_pair(seed: int, integrator: int):
    """rlbench's Ant and Gymnasium's Ant-v4 (its model's integrator set to ``integrator`` on
    both sides) in Gymnasium's reset state for ``seed``."""
    from mujoco import mjx

    from rlbench.envs.locomotion import ANT_V4, MjxLocomotion

    env = MjxLocomotion(ANT_V4)
    env.mj_model.opt.integrator = integrator
    env.sys = mjx.put_model(env.mj_model)
    g = gym.make("Ant-v4").unwrapped
    g.model.opt.integrator = integrator
    g.reset(seed=seed)
    state = jax.jit(env.reset_to)(jnp.asarray(g.data.qpos), jnp.asarray(g.data.qvel))
    return env, g, state


def test_ant_matches_gymnasium_step_for_step_through_its_ground_contacts(x64):
    """With one integrator on both sides (Euler: the engines' RK4s differ, next test), rlbench's
    Ant-v4 (27 observations = qpos[2:] + qvel, without v4's default-off contact forces) and
    Gymnasium's agree from the reset observation on, to 1e-9 in observation and reward, and
    terminate together, for 20 steps of full-range random actions, its first ground contacts
    (steps 2 to 4) and the gait's repeated ones included: contacts, friction, limits, actuators,
    reward terms and the health check, step for step. Without MuJoCo's plane-capsule contact
    frames (rlbench/envs/contact_frames.py) the same check fails at the first contact by 1e-1."""
    import mujoco

    for seed in (3, 4, 5):
        env, g, state = _ant_pair(seed, int(mujoco.mjtIntegrator.mjINT_EULER))
        assert env.observation_size == g.observation_space.shape[0] == 27
        np.testing.assert_allclose(state.obs, g._get_obs(), atol=1e-12)
        step = jax.jit(env.step)
        rng = np.random.default_rng(seed)
        contacts = 0
        for t in range(20):
            action = rng.uniform(-1.0, 1.0, env.action_size)
            obs, reward, terminated, _, _ = g.step(action)
            contacts += g.data.ncon > 0
            state = step(state, jnp.asarray(action))
            np.testing.assert_allclose(state.obs, obs, atol=1e-9, err_msg=f"seed {seed} step {t}")
            np.testing.assert_allclose(state.reward, reward, atol=1e-9)
            assert bool(state.done) == terminated
        assert contacts >= 3, f"seed {seed}: only {contacts} steps end in contact"


def test_mjx_rk4_is_the_textbook_rk4_of_mujocos_own_passes(x64):
    """The difference left between the engines, as a reproducer (docs/environments.md): one
    RK4 step of Gymnasium's Ant model with constraints off, from a unit quaternion. RK4 assembled
    from MuJoCo's own mj_forward and mj_integratePos equals mjx.step to 1e-15, and so does
    rlbench's rolled RK4 step (rlbench/envs/integrator.py, free joint included), while
    mujoco.mj_step (4.0.1) moves the free joint's quaternion 1e-7 away from both. If this starts
    failing on its last assertion, MuJoCo's RK4 changed and Ant's RK4 parity should be
    checked again."""
    import mujoco
    from mujoco import mjx

    from rlbench.envs import integrator

    g = gym.make("Ant-v4").unwrapped
    g.reset(seed=3)
    m = g.model
    m.opt.disableflags = int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    d = mujoco.MjData(m)
    d.qpos[:] = g.data.qpos
    d.qpos[3:7] /= np.linalg.norm(d.qpos[3:7])
    d.qvel[:] = g.data.qvel
    d.ctrl[:] = np.random.default_rng(7).uniform(-1.0, 1.0, m.nu)
    mujoco.mj_forward(m, d)
    h, q0, v0 = m.opt.timestep, d.qpos.copy(), d.qvel.copy()
    vels, accs = [v0], [d.qacc.copy()]
    stage = mujoco.MjData(m)
    stage.ctrl[:] = d.ctrl
    for a in (0.5, 0.5, 1.0):  # the classical tableau's stages
        stage.qpos[:] = q0
        mujoco.mj_integratePos(m, stage.qpos, a * vels[-1], h)
        stage.qvel[:] = v0 + h * a * accs[-1]
        mujoco.mj_forward(m, stage)
        vels.append(stage.qvel.copy())
        accs.append(stage.qacc.copy())
    weights = (1 / 6, 1 / 3, 1 / 3, 1 / 6)
    textbook = q0.copy()
    mujoco.mj_integratePos(m, textbook, sum(w * v for w, v in zip(weights, vels, strict=True)), h)
    stepped = jax.jit(mjx.step)(mjx.put_model(m), mjx.put_data(m, d))
    np.testing.assert_allclose(np.asarray(stepped.qpos), textbook, atol=1e-15)
    assert integrator.uses_rk4(m)
    rolled = jax.jit(lambda x: integrator.rk4_step(mjx.put_model(m), m.jnt_type, x))
    rolled = rolled(mjx.put_data(m, d))
    np.testing.assert_allclose(np.asarray(rolled.qpos), textbook, atol=1e-15)
    for field in ("qvel", "qacc", "qacc_warmstart", "xpos", "time"):
        np.testing.assert_allclose(getattr(rolled, field), getattr(stepped, field), atol=1e-12)
    mujoco.mj_step(m, d)
    assert np.abs(d.qpos[3:7] - textbook[3:7]).max() > 1e-8


def test_capsule_contact_frames_are_mujocos_inside_the_context_and_mjxs_outside(x64):
    """A steep capsule on the floor (one of Ant's legs at its first contact): inside
    contact_frames.mujoco_frames() MJX's contact frame and accelerations equal MuJoCo's; outside
    it, MJX's own fallback frame is returned unchanged (so bodies that do not ask for MuJoCo's
    frames compile exactly the program they did). If MJX ever adopts MuJoCo's frame, the last
    assertion fails and the patch can go."""
    import mujoco
    from mujoco import mjx

    from rlbench.envs.contact_frames import mujoco_frames

    g = gym.make("Ant-v4").unwrapped
    g.reset(seed=3)
    m, d = g.model, g.data
    rng = np.random.default_rng(7)
    while d.ncon == 0:
        g.step(rng.uniform(-0.3, 0.3, m.nu))
    mujoco.mj_forward(m, d)
    mx = mjx.put_model(m)

    def forward(mujoco_like: bool):
        def traced(mx, dx):  # a new function each time: jit's cache keys on it, not the context
            with mujoco_frames() if mujoco_like else contextlib.nullcontext():
                return mjx.forward(mx, dx)

        return jax.jit(traced)(mx, mjx.put_data(m, d))

    contact = d.contact[0]
    axis = d.geom_xmat[contact.geom[1]].reshape(3, 3)[:, 2]
    assert np.hypot(axis[0], axis[1]) < 0.5, "the capsule is not steep: MJX's frame would agree"
    ours, theirs = forward(True), forward(False)
    for dx, same in ((ours, True), (theirs, False)):
        c = dx._impl.contact
        i = int(np.argmin(np.where(np.asarray(c.geom)[:, 1] == contact.geom[1], c.dist, np.inf)))
        frames_agree = np.allclose(np.asarray(c.frame[i]).ravel(), contact.frame, atol=1e-12)
        qacc_agrees = np.allclose(np.asarray(dx.qacc), d.qacc, atol=1e-6)
        assert frames_agree == qacc_agrees == same
