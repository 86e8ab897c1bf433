"""A study's jobs, per run: train -> Gymnasium check -> robustness and video (after the
rendering probe), each a child process in a pool of slots (``pools``): the device's for training
(several runs at once on a GPU under CUDA MPS), the host's for checks and videos."""

from __future__ import annotations

import contextlib
import os
import sys

from rlbench.storage import layout
from rlbench.studies.plan import Plan

STUDY_FILE = layout.STUDY
RENDER_FILE = layout.RENDER  # what the rendering probe found (rlbench.video --probe)
STOP_GRACE_S = 5.0  # after a stop request, SIGKILL what still runs (its last checkpoint is kept)
PROBE_TIMEOUT_S = 120.0  # a renderer that has not drawn one frame by then never will
VIDEO_TIMEOUT_S = 900.0  # a run's videos, every seed's whole episode
MAX_AT_ONCE = 8  # runs at once on one GPU under MPS where the study does not say


def _complete(path: str) -> bool:
    from rlbench.storage import results

    try:
        return bool(results.read_json(path).get("complete"))
    except (OSError, results.RunFileError):
        return False


def pools(plan: Plan, mps_env: dict | None, gpus: list[dict]) -> tuple[dict, str]:
    """The scheduler's slots: ``device`` (training runs) and ``host`` (checks, videos, report),
    each slot an environment overlay; and a line saying where runs train."""
    host = max(1, (os.cpu_count() or 2) // 4)
    if not gpus:
        # the runs train on these cores too: once they are done, as many checks and videos as
        # runs trained side by side (they are lighter than a compile), so none waits for another
        per = plan.per_device or 1
        host_pool = [{"JAX_PLATFORMS": "cpu"}] * max(host, per)
        return {"device": [{}] * per, "host": host_pool}, f"{per} at a time on the CPU"
    host_pool = [{"JAX_PLATFORMS": "cpu"}] * host
    if mps_env is None:  # time-sliced processes lose to one at a time (docs/performance.md)
        per = 1
    else:
        per = plan.per_device or min(len(plan.runs), MAX_AT_ONCE)
    from rlbench.studies.mps import slot_env

    slot = slot_env(mps_env, per)
    device = [{**slot, "CUDA_VISIBLE_DEVICES": str(g["index"])} for _ in range(per) for g in gpus]
    how = "under CUDA MPS" if mps_env else "one at a time (no MPS)"
    return {"device": device, "host": host_pool}, (
        f"{per} at a time on each of {len(gpus)} x {gpus[0]['name']} {how}"
    )


def critical_env(plan: Plan, critical: bool) -> dict:
    """A training job's environment for the plan's ``critical`` setting: the run on the
    critical path keeps the card's defaults; the others are below-normal MPS clients
    (priority) or capped at N% of the SMs (threads:N)."""
    if critical or plan.critical == "none":
        return {}
    if plan.critical == "priority":
        return {"CUDA_MPS_CLIENT_PRIORITY": "1"}
    return {"CUDA_MPS_ACTIVE_THREAD_PERCENTAGE": plan.critical.split(":")[1]}


def order(plan: Plan, predicted: dict | None) -> list[str]:
    """The runs, the longest predicted first (plan order where nothing is predicted), so that
    the run on the study's critical path starts at once."""
    labels = list(plan.runs)
    if not predicted:
        return labels
    return sorted(labels, key=lambda k: -predicted[k].total_s)


def make_jobs(plan: Plan, built: dict, study_dir: str, predicted: dict | None = None) -> list:
    """A study's jobs: per run, train -> Gymnasium check -> video (after the rendering probe).
    ``built``: each run's configs, from ``study_plan.check``; ``predicted``: each run's
    ``costs.Cost``, which orders the runs (``order``) and picks the critical one."""
    from rlbench.envs import GYMNASIUM_IDS, SUITE_ENVS
    from rlbench.studies.jobs import Job

    py, logs = sys.executable, os.path.join(study_dir, "logs")
    jobs = []
    if plan.videos:
        with contextlib.suppress(FileNotFoundError):  # asked again on every start: the host
            os.remove(os.path.join(study_dir, RENDER_FILE))  # may not be the last one
        jobs.append(
            Job(
                "render/probe",
                [py, "-m", "rlbench.video", "--probe", os.path.join(study_dir, RENDER_FILE)],
                label="render",
                done=lambda: os.path.exists(os.path.join(study_dir, RENDER_FILE)),
                pool="host",
                env={"JAX_PLATFORMS": "cpu"},
                log=os.path.join(logs, "render.log"),
                timeout=PROBE_TIMEOUT_S,
                grace=2.0,
            )
        )
    labels = order(plan, predicted)
    for label in labels:
        overrides = plan.runs[label]
        run_cfg, _ = built[label]
        run_dir = os.path.join(study_dir, label)
        if os.path.exists(os.path.join(run_dir, layout.CONFIG)):
            argv = [py, "-m", "rlbench.run", f"resume={run_dir}"]
        else:
            argv = [py, "-m", "rlbench.run", *overrides, f"hydra.run.dir={run_dir}"]
        jobs.append(
            Job(
                f"{label}/train",
                argv,
                label=label,
                done=lambda d=run_dir: _complete(os.path.join(d, layout.SUMMARY)),
                log=os.path.join(logs, f"{label}.train.log"),
                marks={"compiled": r"(compiled|loaded from the compilation cache) in "},
                env=critical_env(plan, label == labels[0] and predicted is not None),
                grace=STOP_GRACE_S,
            )
        )
        if run_cfg.env.name not in GYMNASIUM_IDS:
            continue
        jobs.append(
            Job(
                f"{label}/check",
                [py, "-m", "rlbench.evaluate", run_dir, "--gymnasium", "--mjx-from-summary"]
                + ["--episodes", str(plan.episodes), "--workers", str(_check_workers(plan))],
                label=f"{label} check",
                done=lambda d=run_dir: all(
                    os.path.exists(os.path.join(d, f)) for f in _CHECK_FILES
                ),
                after=(f"{label}/train",),
                pool="host",
                env={"JAX_PLATFORMS": "cpu"},
                skip_reason=lambda d=run_dir: _no_return(d),
                log=os.path.join(logs, f"{label}.check.log"),
            )
        )
        env_cfg = built[label][0].env
        if plan.robustness and env_cfg.name in SUITE_ENVS and env_cfg.model == "gymnasium":
            jobs.append(
                Job(
                    f"{label}/robustness",
                    [py, "-m", "rlbench.robustness", run_dir, "--episodes", str(plan.episodes)],
                    label=f"{label} robustness",
                    done=lambda d=run_dir: os.path.exists(os.path.join(d, layout.ROBUSTNESS)),
                    after=(f"{label}/train",),
                    # MJX episodes by the thousand: the device's work, in a training slot freed
                    pool="device",
                    skip_reason=lambda d=run_dir: _no_return(d),
                    log=os.path.join(logs, f"{label}.robustness.log"),
                )
            )
        if plan.videos:
            steps = [] if plan.video_steps is None else ["--steps", str(plan.video_steps)]
            jobs.append(
                Job(
                    f"{label}/video",
                    [py, "-m", "rlbench.video", run_dir, "--gymnasium-episodes", *steps],
                    label=f"{label} video",
                    done=lambda d=run_dir: os.path.exists(
                        os.path.join(d, layout.VIDEOS, layout.MOSAIC)
                    ),
                    after=("render/probe", f"{label}/check"),
                    pool="host",
                    env={"JAX_PLATFORMS": "cpu"},
                    env_at_start=lambda: _render_env(study_dir),
                    skip_reason=lambda: _render_refusal(study_dir),
                    log=os.path.join(logs, f"{label}.video.log"),
                    timeout=VIDEO_TIMEOUT_S,
                    grace=2.0,
                )
            )
    return jobs


_CHECK_FILES = (layout.GYMNASIUM_EVAL, layout.EPISODES)


def _no_return(run_dir: str) -> str | None:
    from rlbench.storage import results

    missing = results.no_return(results.read_summary(run_dir))
    return f"{missing}; no Gymnasium check or video" if missing else None


def _check_workers(plan: Plan) -> int:
    """Processes for one run's Gymnasium check: its seeds in parallel on a share of the cores."""
    return max(1, min(plan.seeds, (os.cpu_count() or 2) // 4))


def _render_env(study_dir: str) -> dict:
    from rlbench.runtime import rendering
    from rlbench.storage import results

    found = results.read_json(os.path.join(study_dir, RENDER_FILE))
    return rendering.child_env(found["backend"]) if found.get("backend") else {}


def _render_refusal(study_dir: str) -> str | None:
    from rlbench.storage import results

    found = results.read_json(os.path.join(study_dir, RENDER_FILE))
    return None if found.get("backend") else found.get("reason", "no renderer")
