"""docs/results.md's section on the suite's bodies, Walker2d and Ant, from the committed runs
(``results_doc.py`` puts it in the page): each run of ``study=suite`` made as a step of
``benchmarks/plans/suite.toml`` (runs/suite_h200/<body>_<algo>/), beside the public figures.
"""

from __future__ import annotations

import os

from benchmarks.results_doc import RESULTS, _pm, _read, gymnasium_cell

SUITE = "runs/suite_h200"  # benchmarks/plans/suite.toml's run steps, on one H200
RECORD = "suite_h200.json"  # the driver's record of those steps: commands, seconds, exit codes
BODIES = ("walker2d", "ant")
ALGOS = ("ppo", "sac")
CLEANRL = "https://docs.cleanrl.dev/rl-algorithms/"
ZOO = "https://github.com/DLR-RM/rl-baselines3-zoo/blob/master/benchmark.md"
# Public 1M-step returns: CleanRL's mean ± std over its seeds (ppo_continuous_action on the v4
# environments, sac_continuous_action on v2) and the SB3 RL Zoo's one trained agent (v3). v2 to
# v4 are the same body, reward and termination (v3 added constructor options, v4 moved to the
# mujoco bindings). None: no published figure of that kind.
PUBLIC = {
    ("walker2d", "ppo"): ("2,288 ± 572 (v4)", "3,479 (v3)"),
    ("walker2d", "sac"): ("3,591 ± 911 (v2)", "3,863 (v3)"),
    ("ant", "ppo"): (None, "1,327 (v3)"),
    ("ant", "sac"): (None, "4,616 (v3)"),
}
LABELS = {
    "ppo": "tuned PPO (2,048 envs x 16)",
    "sac": "the study's SAC (64 envs x 64 updates)",
}


def suite_runs() -> list[tuple[str, str, str]]:
    """(body, algo, run directory relative to benchmarks/results/) of each committed suite run."""
    out = []
    for body in BODIES:
        for algo in ALGOS:
            rel = f"{SUITE}/{body}_{algo}"
            if os.path.exists(os.path.join(RESULTS, rel, "summary.json")):
                out.append((body, algo, rel))
    return out


def suite_section() -> list[str]:
    runs = suite_runs()
    if not runs:
        return []
    lines = [
        "## Walker2d and Ant beside public figures",
        "",
        "The runs of `study=suite` (`configs/study/suite.yaml`), each made as a step of "
        "`benchmarks/plans/suite.toml` (`<body>_ppo`, `<body>_sac`), a body's two side by side "
        f"on one H200 under MPS, so their seconds are contended ([{RECORD}]"
        f"(../benchmarks/results/{RECORD})): tuned PPO (2,048 environments x 16 steps, 14.9M "
        "steps per seed, the tuned Hopper preset's settings, not tuned for these bodies) and the "
        "study's SAC (64 environments x 64 updates, 1M steps), 5 seeds each. MJX is the "
        "training's final deterministic evaluation; Gymnasium replays the final policies in "
        "Gymnasium's own v4 environment on CPU MuJoCo (10 episodes per seed, seeds within "
        "tolerance of their MJX return). Public figures at 1M steps: "
        f"[CleanRL]({CLEANRL})'s mean ± std over its seeds and the [SB3 RL Zoo]({ZOO})'s one "
        "trained agent, on the version named (v2 to v4 are the same body, reward and "
        "termination). PPO here trains for 14.9M steps, so SAC's row is the like-for-like one.",
        "",
        "| body | run | steps per seed | compile + training s | MJX | Gymnasium | CleanRL, 1M "
        "| SB3 zoo, 1M |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for body, algo, rel in runs:
        d = os.path.join(RESULTS, rel)
        s = _read(os.path.join(d, "summary.json"))
        gym_path = os.path.join(d, "gymnasium_eval.json")
        gym = gymnasium_cell(_read(gym_path) if os.path.exists(gym_path) else None)
        cleanrl, zoo = PUBLIC[(body, algo)]
        lines.append(
            f"| {body} | [{LABELS[algo]}](../benchmarks/results/{rel}/) "
            f"| {s['env_steps_per_seed']:,} "
            f"| {s['compile_seconds']:,.0f} + {s['run_seconds']:,.0f} "
            f"| {_pm(s['final_return_mean'], s['final_return_std'])} | {gym} "
            f"| {cleanrl or ''} | {zoo or ''} |"
        )
    missing = [f"`{b}_{a}`" for b in BODIES for a in ALGOS if (b, a) not in {r[:2] for r in runs}]
    if missing:
        lines += ["", f"Not yet run: the plan's steps {', '.join(missing)}."]
    return [*lines, ""]
