"""docs/results.md from the committed results: one row per run directory under
benchmarks/results/ (its summary.json, config.yaml and gymnasium_eval.json) and one per benchmark
record (benchmarks/results/*.json). Nothing in the page is typed by hand, so no number in it can
drift from its file; tests/test_docs.py regenerates it and fails if it differs.

  python benchmarks/results_doc.py            # rewrite docs/results.md
  python benchmarks/results_doc.py --check    # exit 1 if docs/results.md is not what it makes
"""

from __future__ import annotations

import argparse
import glob
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join(ROOT, "benchmarks", "results")
DOC = os.path.join(ROOT, "docs", "results.md")
sys.path.insert(0, ROOT)  # rlbench from this checkout, installed or not

HEADER = """# Results

Every run and benchmark record committed under `benchmarks/results/`, generated from the files
themselves by `python benchmarks/results_doc.py` (do not edit by hand). A run's row links to its
directory, which holds its `config.yaml`, `summary.json` (command, commit, device, versions,
date), `metrics.csv.gz`, `policy.msgpack` (each seed's final policy, so the numbers can be
replayed: `python -m rlbench.evaluate DIR --gymnasium`) and `gymnasium_eval.json`.

- **MJX**: each seed's final deterministic evaluation in training (mean ± std over seeds; see
  [methods](methods.md)). **Gymnasium**: the same final policies in Gymnasium's own v4
  environment on CPU MuJoCo, 10 episodes per seed, with how many seeds lie within 10% of their
  MJX mean over the same number of episodes.
- **Form**: PPO's environments x rollout steps per seed; SAC's environments x gradient updates
  (of the batch size) per vectorised step. **Solver**: the model files' constraint solver, or
  capped at 4 Newton x 8 line-search iterations.
- **Wall-clock**: training and compiling for all seeds together (a resumed run adds its
  processes'); per trial = that divided by the seeds. A CPU's figure was measured beside other
  work unless the run's notes say otherwise; only a GPU figure with its card is a cost figure.
"""


def run_dirs() -> list[str]:
    """Every run directory (one with a summary.json) under benchmarks/results/runs/, sorted."""
    paths = glob.glob(os.path.join(RESULTS, "runs", "**", "summary.json"), recursive=True)
    return sorted(os.path.dirname(p) for p in paths)


def _read(path: str):
    from rlbench.storage import results

    return results.read_json(path)


def _config(run_dir: str) -> dict:
    from rlbench.storage import results

    return results.read_config(run_dir)


def _form(cfg: dict) -> str:
    """Environments x what each vectorised step feeds: updates of a batch (a replay-buffer
    learner's record has updates_per_step) or rollout steps."""
    a = cfg["algo"]
    if "updates_per_step" in a:
        return f"{a['num_envs']} x {a['updates_per_step']} of {a['batch_size']}"
    return f"{a['num_envs']} x {a['rollout_steps']}"


def _solver(cfg: dict) -> str:
    e = cfg["env"]
    if not e.get("solver_iterations") and not e.get("ls_iterations"):
        return "model"
    return f"{e['solver_iterations']}x{e['ls_iterations']}"


def _pm(mean, std) -> str:
    if mean is None:
        return "diverged"
    return f"{mean:,.0f} ± {std:,.0f}"


def gymnasium_cell(g: dict | None) -> str:
    """A run's Gymnasium replay (its gymnasium_eval.json, None: none) as "mean ± std (seeds
    within tolerance / seeds)"."""
    if g is None:
        return "not checked"
    within = g["within_tolerance_per_seed"]
    return f"{_pm(g['gymnasium_mean'], g['gymnasium_std'])} ({sum(within)}/{len(within)})"


def run_rows(dirs: list[str] | None = None) -> list[str]:
    """The runs table: every run under runs/, or ``dirs``."""
    rows = [
        "| run | algo | env | form | solver | seeds | steps per seed | MJX | Gymnasium "
        "| Gymnasium episodes: min / median / max (failed) | card "
        "| compile + training s | per trial s | date | commit |",
        "|---|---|---|---|---|---:|---:|---:|---:|---:|---|---:|---:|---|---|",
    ]
    from rlbench.reporting.tables import episode_spread

    for d in run_dirs() if dirs is None else dirs:
        path = os.path.join(d, "summary.json")
        s, cfg = _read(path), _config(d)
        rel = os.path.relpath(d, RESULTS)
        gym_path = os.path.join(d, "gymnasium_eval.json")
        if os.path.exists(gym_path):
            g = _read(gym_path)
            gym = gymnasium_cell(g)
            sp = episode_spread(g["gymnasium_returns"])
            q = sp["quantiles"]
            episodes = (
                f"{q[0]:,.0f} / {q[2]:,.0f} / {q[-1]:,.0f} "
                f"({100 * sp['failed_share']:.0f}% of {sp['episodes']})"
            )
        else:
            gym, episodes = gymnasium_cell(None), "not checked"
        wall = s["compile_seconds"] + s["run_seconds"]
        steps = f"{s['env_steps_per_seed']:,}" + ("" if s["complete"] else " (stopped)")
        digest = "" if os.path.exists(os.path.join(d, "policy.msgpack")) else " (sha256)"
        rows.append(
            f"| [{rel}](../benchmarks/results/{rel}/){digest} | {s['algo']} | {s['env']} | {_form(cfg)} "
            f"| {_solver(cfg)} | {s['seeds']} | {steps} "
            f"| {_pm(s['final_return_mean'], s['final_return_std'])} | {gym} | {episodes} "
            f"| {s['device']['device_kind']} | {s['compile_seconds']:,.0f} + {s['run_seconds']:,.0f} "
            f"| {wall / s['seeds']:,.0f} | {s['date'][:10]} | {s['git_revision'][:7]} |"
        )
    return rows


# runs removed because a later committed run answers the same question: (removed, by, why)
REPLACED = (
    (
        "runs/paper_sac_hopper_x64_4x8_1m_h100, runs/paper_sac_halfcheetah_x64_4x8_1m_h200",
        "studies/paper_10_h100/sac_hopper, sac_halfcheetah",
        "the same preset at 10 seeds; the first five of its seeds are the 5-seed comparison",
    ),
    (
        "runs/paper_ppo_hopper_x256_4x8_h200, paper_ppo_halfcheetah_x256_4x8_grid_h200, "
        "paper_ppo_base_hopper_x64_4x8_1m_h100, paper_ppo_base_halfcheetah_x64_4x8_h200",
        "studies/paper_10_h100/ppo_*, ppo_base_*",
        "the study's GPU PPO forms at 10 seeds, at a later commit",
    ),
    (
        "report_hopper_study_1m/, report_halfcheetah_study_1m/",
        "studies/paper_10_h100/report.md",
        "the 5-seed reports of the runs above",
    ),
    (
        "runs/paper_sac_hopper_400k_cpu, runs/paper_sac_halfcheetah_300k_cpu",
        "studies/paper_10_h100/sac_hopper, sac_halfcheetah",
        "the study's SAC at 2 seeds and 300-400k steps on a CPU; the study at 10 seeds and 1M",
    ),
    (
        "runs/fast_sac_h200/tuned_ppo_hopper at 07dd4db (stopped at iteration 342 of 456)",
        "runs/fast_sac_h200/tuned_ppo_hopper at 0f08771",
        "the same preset on the same kind of card, run to its end",
    ),
    (
        "robustness_cpu/robustness.json",
        "each covered run's robustness.json",
        "the same four records, kept once",
    ),
)


def replaced_section() -> list[str]:
    """Which removed runs which committed ones replace, and how a run without its policy file
    is marked."""
    lines = [
        "A run marked (sha256) keeps its policy's digest (`policy.sha256`) instead of the file: "
        "a run kept for its curve (stopped runs, a same-card timing reference), a byte-identical "
        "pair (`determinism_.../deterministic_a` and `deterministic_b` have one digest, which is "
        "the determinism claim), a CPU run (a CPU rerun of its command is bit-identical, so the "
        "digest checks it: `zoo_ppo_halfcheetah_cpu`) or a run whose replay is recorded and whose "
        "file the folder's limit could not hold (the fast SAC pair). Its Gymnasium column is its "
        "replay as recorded. The results folder is held to 20 MiB (`tests/test_results.py`) so "
        "that a GPU call carries it; "
        "`benchmarks/commit_run.py` copies a run in its committed form.",
        "",
        "### Replaced runs",
        "",
        "| removed | replaced by | why |",
        "|---|---|---|",
        *(f"| {a} | {b} | {why} |" for a, b, why in REPLACED),
        "",
    ]
    return lines


def record_rows() -> list[str]:
    rows = ["| record | card | JAX | date | command |", "|---|---|---|---|---|"]
    for path in sorted(glob.glob(os.path.join(RESULTS, "*.json"))):
        r = _read(path)
        name = os.path.basename(path)
        command = (r.get("command") or "").replace("|", "\\|")
        if len(command) > 160:
            command = command[:157] + "..."
        rows.append(
            f"| [{name}](../benchmarks/results/{name}) | {r.get('device', '?')} "
            f"| {r.get('jax_version', '?')} | {str(r.get('date', '?'))[:10]} | `{command}` |"
        )
    return rows


def eval_curve(run_dir: str) -> dict[int, list[float]]:
    """{env steps per seed: each seed's deterministic evaluation return, in seed order} from the
    run's metrics (``rlbench.storage.results.read_metrics``)."""
    import numpy as np

    from rlbench.storage.results import read_metrics

    m = read_metrics(run_dir)
    ev, steps = m["eval_return"], m["env_steps"]
    curve: dict[int, list[float]] = {}
    for seed, i in zip(*np.nonzero(np.isfinite(ev)), strict=True):  # seed-major, as in the file
        curve.setdefault(int(steps[seed, i]), []).append(float(ev[seed, i]))
    return curve


SAC_HOPPER = ("studies/paper_10_h100/sac_hopper",)  # the study's SAC on Hopper, 10 seeds


def sac_hopper_section() -> list[str]:
    """Each SAC Hopper run's seeds: the best evaluation in training, where it came, and the last."""
    lines = [
        "## SAC on Hopper: best against final",
        "",
        "Each seed's best deterministic evaluation in training, the steps where it came, and its "
        "final one. A seed that peaks and then falls ends below what it reached: the gap between "
        "the two columns is what the study SAC Hopper loses late. Runs that try to keep the peak "
        "(layer-normalised critics, the target entropy, two updates per step, the modern SAC "
        "presets) are `benchmarks/plans/sac_hopper.toml`.",
        "",
        "| run | seed | best | at steps | final | final - best |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for d in SAC_HOPPER:
        d = os.path.join(RESULTS, d)
        s = _read(os.path.join(d, "summary.json"))
        rel = os.path.relpath(d, RESULTS)
        curve = eval_curve(d)
        steps = sorted(curve)
        for seed in range(s["seeds"]):
            at = max(steps, key=lambda k: curve[k][seed])
            best, final = curve[at][seed], curve[steps[-1]][seed]
            lines.append(
                f"| [{rel}](../benchmarks/results/{rel}/) | {seed} | {best:,.0f} | {at:,} "
                f"| {final:,.0f} | {final - best:,.0f} |"
            )
    return lines


def study_section() -> list[str]:
    """Each committed study (benchmarks/results/studies/): its command, card, whole-process
    wall-clock, how its runs shared the card, and its runs' table."""
    lines = [
        "## Studies",
        "",
        "Whole studies, each one command (`python -m rlbench.study ...`): every run, its Gymnasium "
        "check, its video still and the study's report.md with the timeline of where the time "
        "went. Wall-clock: the whole process, start to report.",
        "",
    ]
    for path in sorted(glob.glob(os.path.join(RESULTS, "studies", "*", "study.json"))):
        d = os.path.dirname(path)
        rel = os.path.relpath(d, RESULTS)
        r = _read(path)
        last = r["sessions"][-1]
        lines += [
            f"### [{rel}](../benchmarks/results/{rel}/report.md)",
            "",
            f"`{r['command']}` on {last['device']}, {last['where']}: "
            f"{r['wall_seconds'] / 60:.1f} min in all ({last['date'][:10]}).",
            "",
            *run_rows([os.path.join(d, label) for label in r["plan"]["runs"]]),
            "",
        ]
    return lines


def render() -> str:
    from benchmarks import fast_sac_doc, robustness_doc, shape_doc, suite_doc

    return "\n".join(
        [
            HEADER,
            "## Runs",
            "",
            *run_rows(),
            "",
            *replaced_section(),
            *study_section(),
            *suite_doc.suite_section(),
            *fast_sac_doc.pair_section(),
            *fast_sac_doc.diagnosis_section(),
            *shape_doc.shape_section(),
            "",
            *sac_hopper_section(),
            "",
            *robustness_doc.robustness_section(),
            "## Benchmark records",
            "",
            "Speed and scaling measurements; each file names its card, versions, commit and "
            "command ([performance](performance.md) says what each showed).",
            "",
            *record_rows(),
            "",
        ]
    )


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--check", action="store_true", help="compare instead of writing")
    args = p.parse_args(argv)
    text = render()
    if args.check:
        with open(DOC) as f:
            same = f.read() == text
        print("docs/results.md is up to date" if same else "docs/results.md differs: regenerate")
        return 0 if same else 1
    os.makedirs(os.path.dirname(DOC), exist_ok=True)
    with open(DOC, "w") as f:
        f.write(text)
    from benchmarks import fast_sac_doc, shape_doc

    docs = os.path.dirname(DOC)
    shape_doc.shape_figure(os.path.join(docs, "rollout_shape.png"))
    fast_sac_doc.pair_figure(os.path.join(docs, "fast_sac_vs_ppo.png"))
    fast_sac_doc.diagnosis_figure(os.path.join(docs, "fast_sac_hopper.png"))
    print(DOC)
    return 0


if __name__ == "__main__":
    sys.exit(main())
