"""Videos of each seed's final policy: ``python -m rlbench.video RUN_DIR``.

Rolls out one deterministic episode per seed (``rlbench.evaluate.rollouts``), or takes the
episodes the run's Gymnasium check played (``--gymnasium-episodes``), renders them with MuJoCo's
own renderer, headless (``rlbench.rendering`` chooses MUJOCO_GL: EGL on a GPU host, OSMesa
elsewhere), and writes ``videos/seed_<i>.mp4`` and ``videos/mosaic.mp4`` with every seed side by
side, each tile labelled with its seed and return, and ``videos/mosaic.png``, its middle frame.

  python -m rlbench.video --probe FILE   # can this host render and encode? (a study asks once)
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np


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


def write_video(path: str, frames: np.ndarray, fps: float) -> None:
    """An MP4 of frames [T, H, W, 3] written under a temporary name and moved into place (never
    half a file): H.264 through ffmpeg, or VP9 through OpenCV where there is no ffmpeg
    (``rendering.encoder``)."""
    from rlbench.rendering import OPENCV, encoder
    from rlbench.results import atomic_path

    how = encoder()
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
    ``rlbench.evaluate.LoadedRun``; ``rollout``: its ``rollouts`` where already computed;
    ``say(line)`` after each seed."""
    from rlbench.evaluate import rollouts

    # the whole episode, so each label carries the episode's full return
    r = rollout if rollout is not None else rollouts(run)
    if "qpos" not in r:
        raise ValueError("this task has no MuJoCo model to render")
    env = run.env
    stride = frame_stride(env.env.dt, max_fps)
    fps = 1.0 / (env.env.dt * stride)
    out_dir = os.path.join(run.run_dir, "videos")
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
        write_video(path, frames, fps)
        paths.append(path)
        tiles.append(frames)
        if say:
            say(
                f"seed {s + 1}/{len(r['returns'])}: {len(frames)} frames ({time.perf_counter() - t0:.0f} s)"
            )
    path = os.path.join(out_dir, "mosaic.mp4")
    both = mosaic(tiles, columns=min(len(tiles), 3))
    write_video(path, both, fps)
    still = os.path.join(out_dir, "mosaic.png")
    write_still(still, both[len(both) // 2])
    return [*paths, path, still]


def write_still(path: str, frame: np.ndarray) -> None:
    """One frame [H, W, 3] as a PNG (a mosaic's middle frame: what a report or a page shows where
    the MP4s are too large to keep)."""
    from rlbench.results import write_png

    write_png(path, frame)


def probe_main(path: str) -> None:
    """``--probe FILE``: write what ``rendering.probe`` found to FILE (JSON); one line either
    way. Exit 0 once it is known, whatever it found."""
    from rlbench import rendering, results

    found = rendering.probe()
    results.write_json(path, found)
    if found["backend"]:
        print(f"[rlbench.video] MUJOCO_GL={found['backend']} renders; encoder {found['encoder']}")
    else:
        print(f"[rlbench.video] videos skipped: {found['reason']}", file=sys.stderr)


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["--probe"] and len(argv) == 2:
        return probe_main(argv[1])
    p = argparse.ArgumentParser(description="Render every seed's final policy of a run.")
    p.add_argument("run_dir")
    p.add_argument(
        "--gymnasium-episodes",
        action="store_true",
        help="render the episodes the run's Gymnasium check played (rlbench.evaluate "
        "--gymnasium writes them) instead of fresh MJX episodes",
    )
    p.add_argument(
        "--steps", type=int, default=None, help="episode steps to render (default: all, up to 1000)"
    )
    p.add_argument("--width", type=int, default=240, help="pixels per tile")
    p.add_argument("--height", type=int, default=180, help="pixels per tile")
    p.add_argument(
        "--max-fps",
        type=float,
        default=30.0,
        help="playback frame rate cap; steps are skipped so the video plays in real time",
    )
    args = p.parse_args(argv)
    if args.steps is not None and args.steps < 1:
        p.error(f"--steps must be at least 1, got {args.steps}")
    for name in ("width", "height"):
        if not 16 <= getattr(args, name) <= 4096:
            p.error(f"--{name} must be between 16 and 4096 pixels, got {getattr(args, name)}")
    if not (args.max_fps > 0 and np.isfinite(args.max_fps)):
        p.error(f"--max-fps must be a positive number, got {args.max_fps}")
    from rlbench.console import interruptible, quiet

    quiet()
    interruptible(_videos, args, name="rlbench.video")


def _videos(args) -> None:
    from rlbench.evaluate import load_run, read_episodes
    from rlbench.results import RunFileError

    say = lambda line: print(f"[rlbench.video] {line}", file=sys.stderr, flush=True)
    try:
        run = load_run(args.run_dir)
        episodes = read_episodes(args.run_dir) if args.gymnasium_episodes else None
    except RunFileError as e:
        print(f"rlbench.video: {e}", file=sys.stderr)
        sys.exit(2)
    if episodes is None:
        say(f"rolling out {run.run_cfg.seeds} seeds ...")
    try:
        paths = write_videos(run, args.steps, args.width, args.height, args.max_fps, say, episodes)
    except (RuntimeError, ImportError, OSError, ValueError) as e:
        from rlbench.cli import first_line

        print(f"rlbench.video: no video ({type(e).__name__}: {first_line(e)})", file=sys.stderr)
        sys.exit(1)
    for path in paths:
        print(path)


if __name__ == "__main__":
    main()
