"""Trims the carried wheelhouse (.whl) to what the GPU host imports (see setup.sh), 19 MiB with
pyopengl, so that a filming call carries the checkout, the wheels and the GL loaders in
about 40 of its 64 MiB (``benchmarks/gpu/carry.py`` says how much before a call).

Run from the repository root after `bash ../shared/gpu-wheelhouse.sh ...` (the line in setup.sh):
    python benchmarks/gpu/repack_wheels.py
It removes the wheels nothing on the GPU host imports: mujoco_studio (the viewer, 8.7 MB), arch,
rliable, websockets and flask_cors (nothing rlbench, brax's trainers or MJX import; 1.7 MB), and
imageio-ffmpeg (19 MB) with IPython and what it needs (mediapy imports IPython): there videos
are encoded with the OpenCV the GPU image has (VP9, ``rlbench.runtime.rendering.encoder``), and mediapy
is never imported. It keeps pyopengl (MuJoCo's EGL renderer). It rewrites mujoco_mjx without
mujoco/mjx/test_data/ (6.5 MB of MJX's own test models, never read) and tfp_nightly without
substrates/numpy/ and without python/ but for python/internal/, python/__init__.py and
python/version.py (distrax imports only the JAX substrate, which reads those; 7.0 MB -> 2.7 MB;
the SAC tests pass with it), dropping the removed files' lines from each wheel's
dist-info/RECORD.
"""

import pathlib
import zipfile

UNUSED = ("mujoco_studio-", "arch-", "rliable-", "websockets-", "flask_cors-", "jedi-", "parso-")
# the ffmpeg wheel and IPython's family: videos are encoded with the image's OpenCV there
UNUSED += ("imageio_ffmpeg-", "ipython-", "ipython_pygments_lexers-", "matplotlib_inline-")
UNUSED += ("pexpect-", "ptyprocess-", "prompt_toolkit-", "wcwidth-", "stack_data-", "executing-")
UNUSED += ("asttokens-", "pure_eval-", "traitlets-")


_TFP_FILES = (
    "tensorflow_probability/python/__init__.py",
    "tensorflow_probability/python/version.py",
)


def _tfp_keep(name: str) -> bool:
    """Keeps the JAX substrate and the few python/ modules it reads."""
    if name.startswith("tensorflow_probability/substrates/numpy/"):
        return False
    if name.startswith("tensorflow_probability/python/"):
        return name.startswith("tensorflow_probability/python/internal/") or name in _TFP_FILES
    return True


def _mjx_keep(name: str) -> bool:
    return not name.startswith("mujoco/mjx/test_data/")


def repack(path: pathlib.Path, keep, method=zipfile.ZIP_DEFLATED) -> None:
    """Rewrites wheel `path` with only the members `keep` accepts (and their RECORD lines),
    compressed with `method` (pip extracts with Python's zipfile, which reads LZMA too)."""
    tmp = path.with_suffix(".tmp")
    with zipfile.ZipFile(path) as src, zipfile.ZipFile(tmp, "w", method) as dst:
        for info in src.infolist():
            if not keep(info.filename):
                continue
            data = src.read(info.filename)
            if info.filename.endswith(".dist-info/RECORD"):
                lines = data.decode().splitlines()
                data = ("\n".join(ln for ln in lines if keep(ln.split(",", 1)[0])) + "\n").encode()
            info.compress_type = method
            dst.writestr(info, data)
    before, after = path.stat().st_size, tmp.stat().st_size
    tmp.replace(path)
    print(f"{path.name}: {before / 1e6:.1f} MB -> {after / 1e6:.1f} MB")


def main() -> None:
    whl = pathlib.Path(".whl")
    for wheel in sorted(whl.glob("*.whl")):
        if wheel.name.startswith(UNUSED):
            wheel.unlink()
            print(f"removed {wheel.name}")
        elif wheel.name.startswith("mujoco_mjx-"):
            repack(wheel, _mjx_keep)
        elif wheel.name.startswith("tfp_nightly-"):
            repack(wheel, _tfp_keep)
    kept = list(whl.glob("*.whl"))
    print(f"{len(kept)} wheels, {sum(w.stat().st_size for w in kept) / 2**20:.1f} MiB")


if __name__ == "__main__":
    main()
