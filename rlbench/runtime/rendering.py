"""Which OpenGL platform MuJoCo renders with, decided before anything imports MuJoCo's GL
bindings (MuJoCo reads ``MUJOCO_GL`` once, at the import of its renderer), and whether this
host can render and encode at all, found out in child processes that a timeout can kill: a
failed first render can leave MuJoCo's native initialisation locked, so a second render in the
same process waits for ever.

- ``MUJOCO_GL``: the user's own value wins; else EGL on a GPU host and OSMesa elsewhere where
  its library is installed, else EGL, never GLFW (it needs a display and warns on a headless
  machine). The probe then checks that the choice renders.
- MP4s are encoded with the system's ``ffmpeg`` or, where there is none, the one the
  ``imageio-ffmpeg`` wheel ships, else with OpenCV's own FFmpeg (VP9) where OpenCV is there.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

# rlbench's own default is marked, so that child processes, which inherit it, can tell it from
# a user's choice
_DEFAULTED = "RLBENCH_DEFAULT_MUJOCO_GL"
_set = os.environ.get("MUJOCO_GL") or None
USER_CHOICE = None if _set is not None and _set == os.environ.get(_DEFAULTED) else _set
PROBE_TIMEOUT_S = 45.0  # one platform's attempt at one frame


def gpu_host() -> bool:
    return os.path.exists("/dev/nvidia0")


# the shared library each platform loads (PyOpenGL's names), looked up without loading it
_LIBRARY = {"egl": "EGL", "osmesa": "OSMesa"}


def installed(platform: str) -> bool:
    """Whether the platform's GL library is on this host (found, not loaded)."""
    import ctypes.util

    return ctypes.util.find_library(_LIBRARY[platform]) is not None


def candidates() -> list[str]:
    """The platforms to try, in order: the user's alone where set; else those whose library is
    installed (both, in the host's order, where neither is: the probe then says why)."""
    if USER_CHOICE:
        return [USER_CHOICE]
    order = ["egl", "osmesa"] if gpu_host() else ["osmesa", "egl"]
    return [p for p in order if installed(p)] or order


def child_env(platform: str) -> dict:
    """What a child process that renders with ``platform`` needs in its environment: MuJoCo
    sets PyOpenGL's platform from MUJOCO_GL at import, and a parent's value must not outlive a
    change of platform."""
    env = {"MUJOCO_GL": platform}
    if platform in _LIBRARY:
        env["PYOPENGL_PLATFORM"] = platform
    return env


def choose_default() -> None:
    """Set MUJOCO_GL to the first candidate unless the user set it (rlbench's import does this)."""
    if not os.environ.get("MUJOCO_GL"):
        os.environ["MUJOCO_GL"] = os.environ[_DEFAULTED] = candidates()[0]


OPENCV = "opencv"  # encoder(): OpenCV's own FFmpeg, VP9 in MP4


def encoder() -> str:
    """What MP4s are encoded with: an ffmpeg binary's path (the system's, else the one the
    imageio-ffmpeg wheel ships; H.264), or ``OPENCV`` where only OpenCV is there (a GPU image
    with no ffmpeg: its bundled FFmpeg writes VP9, which browsers play too, and no 19 MB wheel
    need travel); RuntimeError naming what to install."""
    found = shutil.which("ffmpeg")
    if found:
        return found
    try:
        import imageio_ffmpeg

        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError) as e:
        if opencv_vp9():
            return OPENCV
        raise RuntimeError(
            f"no ffmpeg to encode MP4s ({e}); pip install imageio-ffmpeg, or install ffmpeg"
        ) from None


def opencv_vp9() -> bool:
    """Whether OpenCV is importable and its FFmpeg opens a VP9 MP4 writer."""
    import tempfile

    try:
        import cv2
    except ImportError:
        return False
    with tempfile.TemporaryDirectory() as d:
        w = cv2.VideoWriter(os.path.join(d, "t.mp4"), cv2.VideoWriter_fourcc(*"vp09"), 30, (16, 16))
        ok = w.isOpened()
        w.release()
    return ok


# One frame of a one-geom model, in a fresh interpreter: exit 0 where the platform renders.
_ONE_FRAME = (
    "import mujoco; m = mujoco.MjModel.from_xml_string("
    "\"<mujoco><worldbody><geom size='1'/></worldbody></mujoco>\"); "
    "r = mujoco.Renderer(m, 16, 16); assert r.render().shape == (16, 16, 3)"
)


def _attempt(platform: str, timeout: float) -> str | None:
    """None where ``platform`` renders a frame in a child process, else why not (one line)."""
    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    env.update(child_env(platform))
    try:
        out = subprocess.run(
            [sys.executable, "-c", _ONE_FRAME],
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
            start_new_session=True,
        )
    except subprocess.TimeoutExpired:
        return f"no frame in {timeout:.0f} s"
    if out.returncode == 0:
        return None
    lines = [ln.strip() for ln in out.stderr.splitlines() if ln.strip()]
    errors = [ln for ln in lines if "Error" in ln or "error" in ln]
    return (errors or lines or [f"exit {out.returncode}"])[-1][:300]


def probe(timeout: float = PROBE_TIMEOUT_S) -> dict:
    """Whether videos can be made here: {"backend": the first platform that renders} with the
    encoder, or {"backend": None, "reason": one line saying why not and what to install}."""
    try:
        ffmpeg = encoder()
    except RuntimeError as e:
        return {"backend": None, "reason": str(e)}
    tried = []
    for platform in candidates():
        why = _attempt(platform, timeout)
        if why is None:
            return {"backend": platform, "encoder": ffmpeg, "tried": tried}
        tried.append(f"MUJOCO_GL={platform}: {why}")
    hint = (
        "set MUJOCO_GL=egl or osmesa (or leave it unset)"
        if USER_CHOICE
        else "install Debian's libosmesa6 (CPU) or run on a GPU host (EGL)"
    )
    return {"backend": None, "reason": f"nothing renders here ({'; '.join(tried)}); {hint}"}
