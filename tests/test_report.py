"""The report's pieces (the whole report of real runs is the quick study's, tests/test_study.py),
and a video of a few frames rendered on the CPU."""

import sys

import numpy as np
import pytest


def test_sparse_series_are_drawn_as_lines_through_their_values():
    """With many environments per seed, episodes end together every few iterations, and
    evaluations run every k-th one; the NaNs between must not hide the curve."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rlbench.analysis.curves import _band

    y = np.full((2, 10), np.nan)
    y[0, [3, 7]] = [1.0, 3.0]
    y[1, [3, 8]] = [2.0, 5.0]
    fig, ax = plt.subplots()
    _band(ax, np.arange(10) * 100, y, "sac")
    mean, seed0, seed1 = ax.lines
    np.testing.assert_array_equal(mean.get_xdata(), [300, 700, 800])
    np.testing.assert_allclose(mean.get_ydata(), [1.5, 3.0, 5.0])
    np.testing.assert_array_equal(seed0.get_xdata(), [300, 700])
    np.testing.assert_array_equal(seed1.get_ydata(), [2.0, 5.0])
    plt.close(fig)


def test_video_of_a_few_frames_on_cpu(tmp_path, renders):
    import mediapy

    from rlbench import envs
    from rlbench.reporting.video import label, mosaic, render_frames, write_video

    env = envs.make("hopper")
    m = env.mj_model
    qpos = np.repeat(m.qpos0[None], 4, 0)
    qpos[:, 3] = np.linspace(0, -1.0, 4)  # bend the thigh so frames differ
    frames = render_frames(m, qpos, np.zeros((4, m.nv)), 96, 64)
    assert frames.shape == (4, 64, 96, 3) and frames.dtype == np.uint8
    assert frames.std() > 5 and not np.array_equal(frames[0], frames[-1])
    tiles = [label(frames, "seed 0  return 1"), label(frames[:2], "seed 1  return 2")]
    video = mosaic(tiles, columns=2)
    assert video.shape == (4, 64, 192, 3)
    path = tmp_path / "mosaic.mp4"
    write_video(str(path), video, fps=10)  # the system's ffmpeg, else imageio-ffmpeg's
    assert len(mediapy.read_video(str(path))) == 4


def test_without_ffmpeg_videos_are_vp9_through_opencv(tmp_path, monkeypatch):
    """Where neither a system ffmpeg nor imageio-ffmpeg's is there (a GPU image, to keep its
    wheelhouse small), the encoder is OpenCV's own FFmpeg: VP9 in an MP4, every frame there,
    in RGB order."""
    pytest.importorskip("cv2", reason="needs OpenCV (the dev extra has it)")
    import shutil

    import mediapy

    from rlbench.reporting.video import write_video
    from rlbench.runtime import rendering

    real = rendering.encoder()
    monkeypatch.setattr(shutil, "which", lambda name: None)
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import fails
    assert rendering.encoder() == rendering.OPENCV
    frames = np.zeros((6, 32, 48, 3), np.uint8)
    frames[..., 0] = 200  # red: a swapped channel order would read back blue
    frames[3:, ..., 1] = 120
    path = tmp_path / "v.mp4"
    write_video(str(path), frames, fps=10)
    monkeypatch.undo()
    mediapy.set_ffmpeg(real)
    back = mediapy.read_video(str(path))
    assert back.shape == frames.shape
    assert np.abs(back.astype(int) - frames).mean() < 12


def _cost_run(steps: int, seconds: float) -> dict:

    summary = {
        "algo": "ppo",
        "env": "halfcheetah",
        "seeds": 5,
        "run_seconds": seconds - 50.0,
        "compile_seconds": 50.0,
        "env_steps_per_seed": steps,
        "device": {"device_kind": "cpu"},
    }
    return {"summary": summary, "dir": "/runs/ppo_hc/"}


def test_cost_compares_only_trials_as_long_as_the_studys():
    from rlbench.reporting.tables import cost

    # 488 PPO iterations of 2048 steps = 999,424 steps: the study's trial; 3600 s over 5 seeds is
    # 720 s a trial against the study's 30 min = 2.5x
    full = cost([_cost_run(999_424, 3600.0)])
    assert "| 720.0 (cpu, 999,424 steps) | 30 | 2.5x |" in full
    short = cost([_cost_run(500_000, 3600.0)])
    assert "n/a (shorter than the study's trials)" in short


def test_frame_stride_plays_in_real_time():
    from rlbench.reporting.video import frame_stride

    assert frame_stride(0.008, 30) == 5  # Hopper: 125 steps/s -> every 5th, 25 fps
    assert frame_stride(0.05, 30) == 1  # HalfCheetah: 20 steps/s, every step
    assert frame_stride(1 / 60, 30) == 2  # exactly twice the cap: every 2nd, 30 fps
    for dt in (0.002, 0.008, 0.01, 0.05):
        k = frame_stride(dt, 30)
        assert 1 / (dt * k) <= 30 + 1e-9 and (k == 1 or 1 / (dt * (k - 1)) > 30)
    with pytest.raises(ValueError, match="max_fps"):
        frame_stride(0.008, 0)


def test_sac_against_each_ppo_run_of_its_environment_by_name():
    """Two PPO runs on one environment each get their comparison, named by run directory (the
    report once kept only the last of them); a PPO run on another environment gets none."""
    from rlbench.reporting.tables import sac_vs_ppo

    def fake(d, algo, env, finals):
        return {"dir": d, "summary": {"algo": algo, "env": env}, "final": np.asarray(finals)}

    runs = [
        fake("/r/sac_hopper", "sac", "hopper", [3000.0, 3100.0, 3200.0]),
        fake("/r/ppo_fast/", "ppo", "hopper", [100.0, 200.0, 300.0]),
        fake("/r/ppo_strict", "ppo", "hopper", [3500.0, 3600.0, 3700.0]),
        fake("/r/ppo_hc", "ppo", "halfcheetah", [1.0, 2.0, 3.0]),
    ]
    text = sac_vs_ppo(runs)
    assert "| hopper | SAC (sac_hopper) > PPO (GAE) (ppo_fast) | 1.00 [1.00, 1.00] |" in text
    assert "| hopper | SAC (sac_hopper) > PPO (GAE) (ppo_strict) | 0.00 [0.00, 0.00] |" in text
    assert "ppo_hc" not in text


def test_final_returns_without_an_evaluation_are_named_as_training_means():
    """A run stopped before its first evaluation reports its last training-episode mean as the
    final return, and the report's caption names it; runs that evaluated are not named."""
    from rlbench.reporting.tables import no_eval_note
    from rlbench.storage.results import final_returns

    nan = np.nan
    evaluated = {
        "eval_return": np.array([[nan, 10.0, nan, 12.0]]),
        "return_mean": np.array([[1.0, 2.0, 3.0, 4.0]]),
    }
    stopped = {
        "eval_return": np.full((2, 4), nan),
        "return_mean": np.array([[1.0, nan, 5.0, nan], [2.0, 6.0, nan, nan]]),
    }
    np.testing.assert_array_equal(final_returns(evaluated), [12.0])
    np.testing.assert_array_equal(final_returns(stopped), [5.0, 6.0])
    runs = [
        {"dir": "/r/evaluated", "metrics": evaluated},
        {"dir": "/r/stopped/", "metrics": stopped},
    ]
    note = no_eval_note(runs)
    assert "stopped" in note and "evaluated" not in note and "training-episode mean" in note
    assert no_eval_note(runs[:1]) == ""
    # one seed evaluated and one not (the same rows as above, stacked): the run is named
    mixed = {k: np.concatenate([evaluated[k], stopped[k][:1]]) for k in evaluated}
    np.testing.assert_array_equal(final_returns(mixed), [12.0, 5.0])
    assert "mixed" in no_eval_note([{"dir": "/r/mixed", "metrics": mixed}])


BLOCKED = """
import sys, threading
from rlbench.runtime.processes import interruptible
print("working", file=sys.stderr, flush=True)
interruptible(threading.Event().wait)  # blocked inside a C call until the end of time
"""


def test_interruptible_work_ends_at_once_on_ctrl_c_or_sigterm():
    """What rlbench.video, .evaluate and .report run under: their work blocked in C (a renderer,
    a compiler) still ends within seconds of SIGINT or SIGTERM, status 130, one line."""
    import os
    import signal
    import subprocess
    import sys
    import time

    for sig in (signal.SIGINT, signal.SIGTERM):
        p = subprocess.Popen(
            [sys.executable, "-c", BLOCKED],
            stderr=subprocess.PIPE,
            text=True,
            env={**os.environ, "JAX_PLATFORMS": "cpu"},
        )
        assert p.stderr.readline().strip() == "working"
        time.sleep(0.5)
        t0 = time.time()
        p.send_signal(sig)
        assert p.wait(timeout=10) == 130 and time.time() - t0 < 5
        assert "interrupted" in p.stderr.read()
