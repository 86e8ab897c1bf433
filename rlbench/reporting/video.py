"""Videos of each seed's final policy: one deterministic episode per seed (fresh MJX rollouts,
or the episodes the run's Gymnasium check played) rendered with MuJoCo's own renderer, headless
(``rlbench.runtime.rendering`` chooses MUJOCO_GL), written as ``videos/seed_<i>.mp4`` and
``videos/mosaic.mp4`` with every seed side by side, each tile labelled with its seed and return,
and ``videos/mosaic.png``, its middle frame (``rlbench.storage.layout`` names them).
"""

from __future__ import annotations

import os
import time

import numpy as np

from rlbench.storage import layout


def render_frames(mj_model, qpos: np.ndarray, qvel: np.ndarray, width: int, height: int):
    """qpos [T, nq], qvel [T, nv] -> uint8 frames [T, H, W, 3] from a camera tracking the torso."""
    import mujoco

    data = mujoco.MjData(mj_model)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, "torso")
    cam.distance, cam.elevation, cam.azimuth = 3.5, -15.0, 90.0
    frames = []
    with mujoco.Renderer(mj_model, height=height, width=width) as renderer:
        for q, v in zip(qpos, qvel, strict=True):
            data.qpos[:], data.qvel[:] = q, v
            mujoco.mj_forward(mj_model, data)
            renderer.update_scene(data, camera=cam)
            frames.append(renderer.render().copy())
    return np.stack(frames)


def label(frames: np.ndarray, text: str) -> np.ndarray:
    """Write ``text`` into the top-left corner of every frame [T, H, W, 3]."""
    from PIL import Image, ImageDraw

    out = np.empty_like(frames)
    for i, f in enumerate(frames):
        img = Image.fromarray(f)
        draw = ImageDraw.Draw(img)
        draw.rectangle([0, 0, 8 + 7 * len(text), 16], fill=(0, 0, 0))
        draw.text((4, 3), text, fill=(255, 255, 255))
        out[i] = np.asarray(img)
    return out


def mosaic(tiles: list[np.ndarray], columns: int) -> np.ndarray:
    """Tiles [T_i, H, W, 3] -> one video; shorter tiles hold their last frame (episode ended)."""
    T = max(t.shape[0] for t in tiles)
    padded = [np.concatenate([t, np.repeat(t[-1:], T - len(t), 0)]) for t in tiles]
    while len(padded) % columns:
        padded.append(np.zeros_like(padded[0]))
    rows = [np.concatenate(padded[i : i + columns], axis=2) for i in range(0, len(padded), columns)]
    return np.concatenate(rows, axis=1)


CRF = 30  # H.264 constant rate factor: a whole 5-seed mosaic in ~2 MB, small enough for git


def frame_stride(dt: float, max_fps: float) -> int:
    """Render every k-th step, the smallest k that keeps playback at or under ``max_fps`` in real
    time: Hopper (dt 0.008 s, 125 steps/s) at 30 fps -> every 5th step, played at 25 fps."""
    if dt <= 0 or max_fps <= 0:
        raise ValueError(f"dt and max_fps must be positive, got dt={dt}, max_fps={max_fps}")
    return max(1, int(np.ceil(1.0 / (dt * max_fps) - 1e-9)))


def write_video(path: str, frames: np.ndarray, fps: float, how: str | None = None) -> None:
    """An MP4 of frames [T, H, W, 3] written under a temporary name and moved into place (never
    half a file): H.264 through ffmpeg, or VP9 through OpenCV where there is no ffmpeg; ``how``:
    what ``rendering.encoder`` chose, asked here where the caller has not."""
    from rlbench.runtime.rendering import OPENCV, encoder
    from rlbench.storage.results import atomic_path

    how = how or encoder()
    tmp, commit = atomic_path(path)
    try:
        if how == OPENCV:
            _write_vp9(tmp, frames, fps)
        else:
            import mediapy

            mediapy.set_ffmpeg(how)
            mediapy.write_video(tmp, frames, fps=fps, crf=CRF)
        commit()
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def _write_vp9(path: str, frames: np.ndarray, fps: float) -> None:
    import cv2

    h, w = frames.shape[1:3]
    writer = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*"vp09"), fps, (w, h))
    try:
        for f in frames:
            writer.write(np.ascontiguousarray(f[..., ::-1]))  # OpenCV takes BGR
    finally:
        writer.release()


def write_videos(
    run,
    steps: int | None = None,
    width: int = 240,
    height: int = 180,
    max_fps: float = 30.0,
    say=None,
    rollout: dict | None = None,
) -> list[str]:
    """One video per seed and a mosaic of all, of the first ``steps`` steps of each seed's
    deterministic episode (the whole episode by default), in real time. ``run`` is a
    ``rlbench.evaluation.loading.LoadedRun``; ``rollout``: its episodes where already played;
    ``say(line)`` after each seed."""
    from rlbench.evaluation.rollouts import rollouts
    from rlbench.runtime.rendering import encoder

    how = encoder()  # once for every video of the run
    # the whole episode, so each label carries the episode's full return
    r = rollout if rollout is not None else rollouts(run)
    if "qpos" not in r:
        raise ValueError("this task has no MuJoCo model to render")
    env = run.env
    stride = frame_stride(env.env.dt, max_fps)
    fps = 1.0 / (env.env.dt * stride)
    out_dir = os.path.join(run.run_dir, layout.VIDEOS)
    os.makedirs(out_dir, exist_ok=True)
    paths, tiles = [], []
    for s in range(r["returns"].shape[0]):
        t0 = time.perf_counter()
        length = int(r["lengths"][s])
        n = max(1, length if steps is None else min(steps, length))
        qpos, qvel = r["qpos"][s, :n:stride], r["qvel"][s, :n:stride]
        frames = render_frames(env.env.mj_model, qpos, qvel, width, height)
        # the episode shown: one fresh deterministic episode (evaluate's key 12345), not the
        # evaluation episodes behind summary.json's final return
        frames = label(frames, f"seed {s}: return {r['returns'][s]:.0f}, {length} steps")
        path = os.path.join(out_dir, f"seed_{s}.mp4")
        write_video(path, frames, fps, how)
        paths.append(path)
        tiles.append(frames)
        if say:
            say(
                f"seed {s + 1}/{len(r['returns'])}: {len(frames)} frames ({time.perf_counter() - t0:.0f} s)"
            )
    path = os.path.join(out_dir, layout.MOSAIC)
    both = mosaic(tiles, columns=min(len(tiles), 3))
    write_video(path, both, fps, how)
    still = os.path.join(out_dir, layout.MOSAIC_STILL)
    write_still(still, both[len(both) // 2])
    return [*paths, path, still]


def write_still(path: str, frame: np.ndarray) -> None:
    """One frame [H, W, 3] as a PNG (a mosaic's middle frame: what a report or a page shows where
    the MP4s are too large to keep)."""
    from rlbench.storage.results import write_png

    write_png(path, frame)
