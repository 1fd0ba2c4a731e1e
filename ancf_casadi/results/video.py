"""MP4 output of animations: RGB frames piped to an ffmpeg executable (H.264, yuv420p).

ffmpeg is found on PATH, else from the optional ``imageio-ffmpeg`` package (``pip install
'ancf_casadi[video]'``, which ships a static binary).  Without either, :func:`find_ffmpeg` is None and the
animation falls back to GIF (:mod:`ancf_casadi.results.pictures` says so in a warning).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np

ENCODE_TIMEOUT_S = 300.0


def find_ffmpeg() -> str | None:
    """The ffmpeg executable: on PATH, else imageio-ffmpeg's, else None."""
    exe = shutil.which("ffmpeg")
    if exe:
        return exe
    try:
        import imageio_ffmpeg  # optional: the ``video`` extra
    except ImportError:
        return None
    try:
        return str(imageio_ffmpeg.get_ffmpeg_exe())
    except RuntimeError:
        return None


def write_mp4(path: Path, frames: list[np.ndarray], fps: int, ffmpeg: str) -> Path:
    """Encode ``frames`` (equal-sized H x W x 3 uint8 arrays) as an MP4 at ``fps`` frames per second.

    Odd sizes are padded by one white row or column (yuv420p needs even ones)."""
    if not frames:
        raise ValueError("frames: an animation needs at least one frame")
    h, w = frames[0].shape[:2]
    H, W = h + h % 2, w + w % 2
    cmd = [
        ffmpeg, "-y", "-loglevel", "error",
        "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{W}x{H}", "-r", str(int(fps)), "-i", "-",
        "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-movflags", "+faststart", str(path),
    ]  # fmt: skip
    buf = np.full((H, W, 3), 255, dtype=np.uint8)
    data = bytearray()
    for f in frames:
        buf[:h, :w] = f[..., :3]
        data += buf.tobytes()
    done = subprocess.run(cmd, input=bytes(data), capture_output=True, timeout=ENCODE_TIMEOUT_S, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"ffmpeg failed ({done.returncode}): {done.stderr.decode(errors='replace').strip()[:200]}")
    return Path(path)
