"""Videos of whole episodes (``eval --video``, ``render``): MP4 (H.264, via imageio-ffmpeg,
the ``video`` extra) or GIF, headless (``MUJOCO_GL=egl`` or ``osmesa``).

The path is checked before anything is rendered. At the default 320x240 and the task's
20 Hz, one 200-step episode is about 0.1-0.3 MB as MP4; GIFs keep every second frame at
240x180 so one episode stays near 1 MB.
"""

from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path
from typing import Any

from sdrl_bench.config.files import atomic_write_bytes
from sdrl_bench.run.evaluation import run_episode

FORMATS = (".mp4", ".gif")
MP4_SIZE = (240, 320)  # (height, width) px
GIF_SIZE = (180, 240)
GIF_STRIDE = 2  # every second frame: 10 fps at 20 Hz


def check_video_path(path: Path | str) -> Path:
    """The path as a ``Path``, or a ``ValueError`` naming what is wrong (before rendering)."""
    path = Path(path)
    if path.suffix.lower() not in FORMATS:
        raise ValueError(
            f"video {path}: unknown extension {path.suffix or '(none)'!r}; use .mp4 or .gif"
        )
    if not path.parent.is_dir():
        raise ValueError(f"video {path}: folder {path.parent} does not exist")
    if path.suffix.lower() == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise ValueError(
                f"video {path}: MP4 needs imageio-ffmpeg (pip install 'sdrl-bench[video]'); "
                "or give a .gif path"
            ) from None
    return path


def render_size(path: Path) -> tuple[int, int]:
    return MP4_SIZE if path.suffix.lower() == ".mp4" else GIF_SIZE


def record(env: Any, policy: Any, seeds: list[int], path: Path) -> Path:
    """Render ``policy``'s episodes on ``seeds`` (``env`` built with ``render_mode="rgb_array"``
    at ``render_size(path)``) into ``path``, which ``check_video_path`` returned (callers check
    it first, before building anything); returns it."""
    frames: list[Any] = []
    for seed in seeds:
        run_episode(env, policy, seed, on_step=lambda: frames.append(env.render()))
    return write_video(frames, path, env.metadata.get("render_fps", 20))


def write_video(frames: list[Any], path: Path, fps: float) -> Path:
    """Write rendered frames (``fps`` frames per second) to ``path``, checked by
    ``check_video_path``: MP4 as they are, GIF every ``GIF_STRIDE``-th."""
    if path.suffix.lower() == ".mp4":
        _write_mp4(frames, path, fps)
    else:
        _write_gif(frames[::GIF_STRIDE], path, fps / GIF_STRIDE)
    return path


def _write_mp4(frames: list[Any], path: Path, fps: float) -> None:
    import imageio_ffmpeg

    height, width = frames[0].shape[:2]
    fd, tmp = tempfile.mkstemp(suffix=".mp4", dir=path.parent)
    os.close(fd)
    try:
        writer = imageio_ffmpeg.write_frames(
            tmp,
            (width, height),
            fps=fps,
            codec="libx264",
            pix_fmt_out="yuv420p",
            output_params=["-crf", "28"],
            macro_block_size=8,
        )
        writer.send(None)
        for frame in frames:
            writer.send(frame.tobytes())
        writer.close()
        os.replace(tmp, path)  # atomic: a complete file or none
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _write_gif(frames: list[Any], path: Path, fps: float) -> None:
    from PIL import Image

    # One adaptive 64-colour palette per frame: a third of the size of PIL's default.
    images = [Image.fromarray(f).quantize(colors=64) for f in frames]
    buffer = io.BytesIO()
    images[0].save(
        buffer,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=round(1000 / fps),
        loop=0,
        optimize=True,
    )
    atomic_write_bytes(path, buffer.getvalue())
