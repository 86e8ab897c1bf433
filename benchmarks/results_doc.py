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
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join(ROOT, "benchmarks", "results")
DOC = os.path.join(ROOT, "docs", "results.md")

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


def _read(path: str):
    with open(path) as f:
        return json.load(f)


def _config(run_dir: str) -> dict:
    import yaml

    with open(os.path.join(run_dir, "config.yaml")) as f:
        return yaml.safe_load(f)


def _form(cfg: dict) -> str:
    a = cfg["algo"]
    if a["name"] == "sac":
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


def run_rows() -> list[str]:
    rows = [
        "| run | algo | env | form | solver | seeds | steps per seed | MJX | Gymnasium | card "
        "| compile + training s | per trial s | date | commit |",
        "|---|---|---|---|---|---:|---:|---:|---:|---|---:|---:|---|---|",
    ]
    paths = sorted(glob.glob(os.path.join(RESULTS, "runs", "**", "summary.json"), recursive=True))
    for path in paths:
        d = os.path.dirname(path)
        s, cfg = _read(path), _config(d)
        rel = os.path.relpath(d, RESULTS)
        gym_path = os.path.join(d, "gymnasium_eval.json")
        if os.path.exists(gym_path):
            g = _read(gym_path)
            within = g["within_tolerance_per_seed"]
            gym = f"{_pm(g['gymnasium_mean'], g['gymnasium_std'])} ({sum(within)}/{len(within)})"
        else:
            gym = "not checked"
        wall = s["compile_seconds"] + s["run_seconds"]
        steps = f"{s['env_steps_per_seed']:,}" + ("" if s["complete"] else " (stopped)")
        rows.append(
            f"| [{rel}](../benchmarks/results/{rel}/) | {s['algo']} | {s['env']} | {_form(cfg)} "
            f"| {_solver(cfg)} | {s['seeds']} | {steps} "
            f"| {_pm(s['final_return_mean'], s['final_return_std'])} | {gym} "
            f"| {s['device']['device_kind']} | {s['compile_seconds']:,.0f} + {s['run_seconds']:,.0f} "
            f"| {wall / s['seeds']:,.0f} | {s['date'][:10]} | {s['git_revision'][:7]} |"
        )
    return rows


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


SHAPES = "runs/ppo_hopper_rollout_shape_cpu"


def shape_rows() -> list[tuple[str, int, int, list[float]]]:
    """(run, environments, steps per environment, final returns per seed) of the study PPO's
    rollout-shape runs on Hopper: the same 2,048 samples per update, collected in other shapes."""
    out = []
    for path in sorted(glob.glob(os.path.join(RESULTS, SHAPES, "*", "summary.json"))):
        d = os.path.dirname(path)
        s, cfg = _read(path), _config(d)
        if s["env_steps_per_seed"] != 98_304:
            continue
        a = cfg["algo"]
        out.append(
            (os.path.basename(d), a["num_envs"], a["rollout_steps"], s["final_return_per_seed"])
        )
    return sorted(out, key=lambda r: r[2])


def shape_figure(path: str) -> None:
    """Final return against rollout shape (docs/rollout_shape.png): each seed, and the mean."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = shape_rows()
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for i, (*_, finals) in enumerate(rows):
        ax.scatter([i] * len(finals), finals, color="tab:blue", alpha=0.6)
        ax.plot([i - 0.2, i + 0.2], [sum(finals) / len(finals)] * 2, color="tab:blue", lw=2)
    ax.set_xticks(range(len(rows)), [f"{e} envs x {t}" for _, e, t, _ in rows])
    ax.set_ylabel("final return (98,304 steps)")
    ax.set_title("Study PPO on Hopper: 2,048 samples per update, other shapes")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def shape_section() -> list[str]:
    rows = shape_rows()
    lines = [
        "## PPO's rollout shape on Hopper",
        "",
        "The study's PPO with GAE on Hopper, the same hyperparameters and 2,048 samples per update "
        "collected as different numbers of environments x steps, solver capped, 98,304 steps per "
        f"seed on the CPU ([{SHAPES}](../benchmarks/results/{SHAPES}/), `run.sh` there has the "
        "commands). Longer segments learn faster at this small scale. The 1M-step, 5-seed "
        "ablation on a GPU (shapes, the solver cap, staggered starts, advantages normalised "
        "over the rollout) is `benchmarks/plans/learning.toml`, not yet run.",
        "",
        "![final return against rollout shape](rollout_shape.png)",
        "",
        "| shape | seeds | final returns |",
        "|---|---:|---|",
    ]
    for _, envs, steps, finals in rows:
        lines.append(
            f"| {envs} envs x {steps} | {len(finals)} | {', '.join(f'{x:,.0f}' for x in finals)} |"
        )
    return lines


def render() -> str:
    return "\n".join(
        [
            HEADER,
            "## Runs",
            "",
            *run_rows(),
            "",
            *shape_section(),
            "",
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
    shape_figure(os.path.join(os.path.dirname(DOC), "rollout_shape.png"))
    print(DOC)
    return 0


if __name__ == "__main__":
    sys.exit(main())
