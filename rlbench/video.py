"""Videos of each seed's final policy: ``python -m rlbench.video RUN_DIR``.

Rolls out one deterministic episode per seed (``rlbench.evaluate.rollouts``), renders it with
MuJoCo's own renderer, headless (set MUJOCO_GL=egl on a GPU host, osmesa on a CPU, before
running), and writes ``videos/seed_<i>.mp4`` and ``videos/mosaic.mp4`` with every seed side by
side, each tile labelled with its seed and return.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl" if os.path.exists("/dev/nvidia0") else "osmesa")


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


def write_videos(
    run_dir: str,
    steps: int | None = None,
    width: int = 240,
    height: int = 180,
    max_fps: float = 30.0,
) -> list[str]:
    """One video per seed and a mosaic of all, of the first ``steps`` steps of each seed's
    deterministic episode (the whole episode by default), in real time."""
    import mediapy

    from rlbench.evaluate import load_run, rollouts

    _, _, env, _ = load_run(run_dir)
    r = rollouts(run_dir)  # the whole episode, so each label carries the episode's full return
    if "qpos" not in r:
        raise ValueError("this task has no MuJoCo model to render")
    stride = frame_stride(env.env.dt, max_fps)
    fps = 1.0 / (env.env.dt * stride)
    out_dir = os.path.join(run_dir, "videos")
    os.makedirs(out_dir, exist_ok=True)
    paths, tiles = [], []
    for s in range(r["returns"].shape[0]):
        n = max(1, int(r["lengths"][s]) if steps is None else min(steps, int(r["lengths"][s])))
        qpos, qvel = r["qpos"][s, :n:stride], r["qvel"][s, :n:stride]
        frames = render_frames(env.env.mj_model, qpos, qvel, width, height)
        frames = label(frames, f"seed {s}  return {r['returns'][s]:.0f}")
        path = os.path.join(out_dir, f"seed_{s}.mp4")
        mediapy.write_video(path, frames, fps=fps, crf=CRF)
        paths.append(path)
        tiles.append(frames)
    path = os.path.join(out_dir, "mosaic.mp4")
    mediapy.write_video(path, mosaic(tiles, columns=min(len(tiles), 3)), fps=fps, crf=CRF)
    return [*paths, path]


def main(argv=None):
    p = argparse.ArgumentParser(description="Render every seed's final policy of a run.")
    p.add_argument("run_dir")
    p.add_argument(
        "--steps", type=int, default=None, help="episode steps to render (default: all, up to 1000)"
    )
    p.add_argument("--width", type=int, default=240)
    p.add_argument("--height", type=int, default=180)
    p.add_argument(
        "--max-fps",
        type=float,
        default=30.0,
        help="playback frame rate cap; steps are skipped so the video plays in real time",
    )
    args = p.parse_args(argv)
    if args.steps is not None and args.steps < 1:
        p.error(f"--steps must be at least 1, got {args.steps}")
    for path in write_videos(args.run_dir, args.steps, args.width, args.height, args.max_fps):
        print(path)


if __name__ == "__main__":
    main()
