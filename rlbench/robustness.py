"""Robustness to perturbed physics: ``python -m rlbench.robustness RUN_DIR... [--out DIR]``
(``rlbench-robustness`` once installed). What is perturbed, and how: ``DEFINITIONS`` (also in
``--help`` and in every record).

Writes ``<RUN>/robustness.json`` per run, and with ``--out``: ``robustness.json`` (every run),
``robustness.md`` (a table per perturbation) and ``robustness_<env>.png`` (return against each
perturbation, one line per run, mean over seeds with a 95% bootstrap interval).
"""

from __future__ import annotations

import argparse
import copy
import os
import sys

import numpy as np

from rlbench import results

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
RESULT_FILE = "robustness.json"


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


def returns(run, setting_list: list[dict], episodes: int = 10, seed: int = 12345) -> np.ndarray:
    """Deterministic returns of every seed's final policy under every setting, in one program:
    [settings, seeds, episodes]. Seed s's episodes start from the keys ``rlbench.evaluate``
    gives it, under every setting."""
    import jax
    import jax.numpy as jnp

    from rlbench.parallel import over_seeds
    from rlbench.training import run_episodes

    check_perturbable(run)
    factors = {k: jnp.asarray([s[k] for s in setting_list], jnp.float32) for k in KINDS}
    keys = jax.random.split(jax.random.PRNGKey(seed), run.run_cfg.trials)

    def one_setting(f):
        env = perturbed_env(run.env, f)

        def one_seed(policy, key):
            return run_episodes(env, lambda obs: run.act(policy, obs), key, episodes)[0]

        return over_seeds(one_seed, batched=2)(run.policy, keys)

    return np.asarray(jax.jit(jax.vmap(one_setting))(factors))


def summarize(run, setting_list: list[dict], r: np.ndarray) -> dict:
    """A run's record: per setting its returns [seeds, episodes]; per kind the curve (values in
    order, the nominal among them) of per-seed means, their mean and 95% bootstrap interval."""
    from rlbench import provenance
    from rlbench.analysis import stats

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


def table(records: list[dict], level: str = "##") -> str:
    """Per kind (a heading of ``level``), a row per run: its mean return at each value."""
    from rlbench.report import ret

    parts = []
    for kind in KINDS:
        values = [row["value"] for row in records[0]["curves"][kind]]
        head = " | ".join(f"{v:g}" for v in values)
        parts += [f"{level} {kind}", "", f"| run | algo | env | {head} |"]
        parts.append("|---|---|---|" + "---:|" * len(values))
        for rec in records:
            cells = " | ".join(
                "" if row["mean"] is None else ret(row["mean"]) for row in rec["curves"][kind]
            )
            name = os.path.basename(os.path.normpath(rec["run"]))
            parts.append(f"| {name} | {rec['algo']} | {rec['env']} | {cells} |")
        parts.append("")
    return "\n".join(parts)


def section(run_dirs: list[str], out_dir: str) -> str:
    """A report's robustness part: per environment, the figure of every run evaluated
    (``RESULT_FILE`` in its directory, e.g. PPO's beside SAC's) and the tables."""
    records = [
        results.read_json(os.path.join(d, RESULT_FILE))
        for d in dict.fromkeys(run_dirs)
        if os.path.exists(os.path.join(d, RESULT_FILE))
    ]
    if not records:
        return "Not evaluated (`python -m rlbench.robustness RUN...`)."
    parts = [" ".join(DEFINITIONS.split()), ""]
    for env in dict.fromkeys(r["env"] for r in records):
        of_env = [r for r in records if r["env"] == env]
        fig = draw(of_env, os.path.join(out_dir, f"robustness_{env}.png"))
        parts += [f"![robustness on {env}]({os.path.basename(fig)})", "", table(of_env, "###"), ""]
    return "\n".join(parts)


def draw(records: list[dict], path: str) -> str:
    """robustness.png: one panel per kind, return against its value, one line per run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(KINDS), figsize=(4 * len(KINDS), 3.6), squeeze=False)
    for ax, kind in zip(axes[0], KINDS, strict=True):
        for rec in records:
            rows = [row for row in rec["curves"][kind] if row["mean"] is not None]
            x = np.asarray([row["value"] for row in rows])
            m = np.asarray([row["mean"] for row in rows])
            lo = np.asarray([row["ci95"][0] for row in rows])
            hi = np.asarray([row["ci95"][1] for row in rows])
            label = (
                f"{os.path.basename(os.path.normpath(rec['run']))} ({rec['algo']}, {rec['env']})"
            )
            (line,) = ax.plot(x, m, marker="o", label=label)
            ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.2)
        ax.set_xlabel("noise std" if kind == "obs_noise" else f"{kind} x")
        ax.set_title(kind)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("return (mean over seeds, 95% CI)")
    axes[0][-1].legend(fontsize=7)
    fig.tight_layout()
    results.write_png(path, fig, dpi=110)
    plt.close(fig)
    return path


def evaluate_runs(
    run_dirs,
    out=None,
    episodes=10,
    seed=12345,
    scales=DEFAULT_SCALES,
    noise=DEFAULT_NOISE,
    say=print,
) -> list[dict]:
    """Every run read and checked first, then each evaluated and its record written."""
    from rlbench.evaluate import load_run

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
    if out:
        os.makedirs(out, exist_ok=True)
        results.write_json(os.path.join(out, RESULT_FILE), {"runs": records})
        text = "# Robustness to perturbed physics\n\n" + table(records)
        results.atomic_write(os.path.join(out, "robustness.md"), text)
        for env in dict.fromkeys(r["env"] for r in records):
            draw(
                [r for r in records if r["env"] == env], os.path.join(out, f"robustness_{env}.png")
            )
        say(f"wrote {os.path.join(out, 'robustness.md')} and a figure per environment")
    return records


def _floats(text: str, name: str) -> tuple:
    try:
        values = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise SystemExit(
            f"rlbench.robustness: {name} must be comma-separated numbers; got {text!r}"
        ) from None
    if not values or any(not np.isfinite(v) or v < 0 for v in values):
        raise SystemExit(f"rlbench.robustness: {name} must be finite numbers >= 0; got {text!r}")
    return values


def main(argv=None) -> None:
    p = argparse.ArgumentParser(
        description=f"{__doc__}\n{DEFINITIONS}", formatter_class=argparse.RawTextHelpFormatter
    )
    p.add_argument("runs", nargs="+", help="run directories (rlbench.run's layout)")
    p.add_argument("--out", default=None, help="folder for robustness.md/.png/.json of all runs")
    p.add_argument("--episodes", type=int, default=10, help="episodes per seed and setting")
    p.add_argument("--seed", type=int, default=12345, help="key of the episodes' initial states")
    p.add_argument(
        "--scales",
        default=",".join(map(str, DEFAULT_SCALES)),
        help="factors for mass, friction, actuator_gain and gravity",
    )
    p.add_argument(
        "--noise",
        default=",".join(map(str, DEFAULT_NOISE)),
        help="observation noise standard deviations",
    )
    args = p.parse_args(argv)
    if args.episodes < 1:
        raise SystemExit(f"rlbench.robustness: --episodes must be >= 1; got {args.episodes}")
    scales, noise = _floats(args.scales, "--scales"), _floats(args.noise, "--noise")
    if any(s == 0 for s in scales):
        raise SystemExit(
            "rlbench.robustness: --scales must be > 0 (a body without mass or gravity "
            "reversed is not a perturbation)"
        )
    try:
        evaluate_runs(
            args.runs,
            args.out,
            args.episodes,
            args.seed,
            scales,
            noise,
            say=lambda t: print(f"[rlbench.robustness] {t}", file=sys.stderr, flush=True),
        )
    except results.RunFileError as e:
        raise SystemExit(f"rlbench.robustness: {e}") from None


if __name__ == "__main__":
    main()
