"""Robustness to perturbed physics, computed: every seed's final policy plays deterministic
episodes on bodies perturbed one way at a time, every (setting, seed, episode) in one MJX
program per run (``returns``), summarised per run into a record written beside its files
(``evaluate_runs``). What is perturbed, and how: ``DEFINITIONS`` (also in ``--help`` and in
every record). ``rlbench.reporting.robustness`` draws and tabulates the records;
``python -m rlbench.robustness`` does both."""

from __future__ import annotations

import copy
import os
import sys

import numpy as np

from rlbench.evaluation.rollouts import EPISODE_SEED, episode_keys
from rlbench.storage import layout, results

DEFINITIONS = """\
Every seed's final policy plays deterministic episodes on perturbed bodies, one perturbation at
a time (the others nominal), every (perturbation, seed, episode) in one MJX program per run:
mass (every body's mass and rotational inertia times the factor: a uniformly denser or lighter
body; the constraint solver's precomputed inverse weights stay the nominal model's, as in MJX
domain randomisation), friction (every geom's sliding friction coefficient times the factor),
actuator_gain (every actuator's gain, the force per unit of control, times the factor), gravity
(the gravity vector times the factor) and obs_noise (Gaussian noise of this standard deviation
added to every observation the policy acts on; the environment's state, rewards and
terminations are untouched). Each seed's episodes start from the same random initial states
under every perturbation, so differences between settings are the perturbation's; at the
nominal setting the returns are the plain evaluation's (rlbench.evaluate's MJX returns, to
float32 rounding). A
run's value at a setting is the mean over seeds of each seed's mean episode return, with a 95%
bootstrap interval over seeds."""

KINDS = ("mass", "friction", "actuator_gain", "gravity", "obs_noise")
NOMINAL = {"mass": 1.0, "friction": 1.0, "actuator_gain": 1.0, "gravity": 1.0, "obs_noise": 0.0}
DEFAULT_SCALES = (0.5, 0.75, 1.0, 1.25, 1.5)
DEFAULT_NOISE = (0.0, 0.01, 0.03, 0.1)
RESULT_FILE = layout.ROBUSTNESS


def settings(scales=DEFAULT_SCALES, noise=DEFAULT_NOISE) -> list[dict]:
    """The settings evaluated: the nominal one first, then each kind's other values with every
    other kind nominal. -> [{"kind": k or "nominal", "value": v, **factors}]."""
    out = [{"kind": "nominal", "value": None, **NOMINAL}]
    for kind in KINDS:
        for v in noise if kind == "obs_noise" else scales:
            if v != NOMINAL[kind]:
                out.append({"kind": kind, "value": float(v), **NOMINAL, kind: float(v)})
    return out


def perturb(sys_, f: dict):
    """An ``mjx.Model`` with the factors ``f`` (traced scalars, ``KINDS`` but obs_noise) applied."""
    return sys_.replace(
        body_mass=sys_.body_mass * f["mass"],
        body_inertia=sys_.body_inertia * f["mass"],
        geom_friction=sys_.geom_friction.at[:, 0].multiply(f["friction"]),
        actuator_gainprm=sys_.actuator_gainprm.at[:, 0].multiply(f["actuator_gain"]),
        opt=sys_.opt.replace(gravity=sys_.opt.gravity * f["gravity"]),
    )


class NoisyObservations:
    """A ``TrainEnv`` whose observations, as the policy sees them, carry Gaussian noise of std
    ``std`` (a traced scalar), drawn per episode and step from the episode's own key; rewards,
    terminations and ``final_obs`` are the environment's."""

    def __init__(self, env, std):
        self.env, self.std = env, std
        self.episode_length = env.episode_length
        self.action_size = env.action_size
        self.observation_size = env.observation_size

    def _noisy(self, ts):
        import jax

        key = jax.random.fold_in(jax.random.fold_in(ts.key, 0x0B5E), ts.episode_length)
        return ts.replace(obs=ts.obs + self.std * jax.random.normal(key, ts.obs.shape))

    def reset(self, key):
        return self._noisy(self.env.reset(key))

    def step(self, ts, action):
        return self._noisy(self.env.step(ts, action))


def perturbed_env(train_env, f: dict):
    """The run's training environment with the factors ``f`` applied (``perturb``), its time
    limit and auto-reset unchanged, observations noisy (``NoisyObservations``)."""
    inner = copy.copy(train_env.env)
    inner.sys = perturb(train_env.env.sys, f)
    env = copy.copy(train_env)
    env.env = inner
    return NoisyObservations(env, f["obs_noise"])


def check_perturbable(run) -> None:
    """RunFileError unless the run's environment is a MuJoCo body rlbench can perturb."""
    from rlbench.envs import MjxLocomotion

    if not isinstance(run.env.env, MjxLocomotion):
        raise results.RunFileError(
            f"{run.run_dir}: env.name={run.run_cfg.env.name} env.model={run.run_cfg.env.model} "
            "cannot be perturbed; robustness needs a MuJoCo task with env.model=gymnasium"
        )


def returns(
    run, setting_list: list[dict], episodes: int = 10, seed: int = EPISODE_SEED
) -> np.ndarray:
    """Deterministic returns of every seed's final policy under every setting, in one program:
    [settings, seeds, episodes]. Seed s's episodes start from the keys ``episode_keys``
    gives it, under every setting."""
    import jax
    import jax.numpy as jnp

    from rlbench.core.parallel import over_seeds
    from rlbench.training import run_episodes

    check_perturbable(run)
    factors = {k: jnp.asarray([s[k] for s in setting_list], jnp.float32) for k in KINDS}
    keys = episode_keys(run.run_cfg.trials, seed)

    def one_setting(f):
        env = perturbed_env(run.env, f)

        def one_seed(policy, key):
            return run_episodes(env, lambda obs: run.act(policy, obs), key, episodes)[0]

        return over_seeds(one_seed, batched=2)(run.policy, keys)

    return np.asarray(jax.jit(jax.vmap(one_setting))(factors))


def summarize(run, setting_list: list[dict], r: np.ndarray) -> dict:
    """A run's record: per setting its returns [seeds, episodes]; per kind the curve (values in
    order, the nominal among them) of per-seed means, their mean and 95% bootstrap interval."""
    from rlbench.analysis import stats
    from rlbench.storage import provenance

    per_seed = r.mean(axis=2)  # [settings, seeds]
    curves = {}
    for kind in KINDS:
        idx = [0] + [i for i, s in enumerate(setting_list) if s["kind"] == kind]
        order = sorted(idx, key=lambda i: setting_list[i][kind])
        rows = []
        for i in order:
            m = per_seed[i][np.isfinite(per_seed[i])]
            lo, hi = stats.stratified_bootstrap_ci(m, statistic=np.mean) if m.size else (None,) * 2
            rows.append(
                {
                    "value": setting_list[i][kind],
                    "mean": float(m.mean()) if m.size else None,
                    "ci95": [lo, hi],
                    "per_seed_mean": per_seed[i].tolist(),
                }
            )
        curves[kind] = rows
    return {
        "run": run.run_dir,
        "algo": run.run_cfg.algo,
        "env": run.run_cfg.env.name,
        "seeds": run.run_cfg.trials,
        "episodes": int(r.shape[2]),
        "definitions": DEFINITIONS,
        "settings": setting_list,
        "returns": r.tolist(),
        "curves": curves,
        **provenance.environment_record(sys.argv),
    }


def evaluate_runs(
    run_dirs,
    episodes=10,
    seed=EPISODE_SEED,
    scales=DEFAULT_SCALES,
    noise=DEFAULT_NOISE,
    say=print,
) -> list[dict]:
    """Every run read and checked first, then each evaluated and its record written to its
    directory (``layout.ROBUSTNESS``); -> the records."""
    from rlbench.evaluation.loading import load_run

    runs = [load_run(d) for d in run_dirs]
    for run in runs:
        check_perturbable(run)
    setting_list = settings(scales, noise)
    records = []
    for run in runs:
        say(
            f"{run.run_dir}: {len(setting_list)} settings x {run.run_cfg.trials} seeds x "
            f"{episodes} episodes"
        )
        rec = summarize(run, setting_list, returns(run, setting_list, episodes, seed))
        results.write_json(os.path.join(run.run_dir, RESULT_FILE), rec)
        nominal = rec["curves"]["mass"][[r["value"] for r in rec["curves"]["mass"]].index(1.0)]
        say(
            f"{run.run_dir}: nominal {nominal['mean']:,.1f}; "
            + "; ".join(
                f"{k} {rows[0]['value']:g}..{rows[-1]['value']:g}: "
                f"{rows[0]['mean']:,.0f}..{rows[-1]['mean']:,.0f}"
                for k, rows in rec["curves"].items()
                if rows[0]["mean"] is not None
            )
        )
        records.append(rec)
    return records
