"""Videos: MP4 by default and GIF, each episode under 1 MB, no visual-aid sites in the frames,
and a bad path fails before anything renders."""

from __future__ import annotations

import numpy as np
import pytest

import sdrl_bench
from sdrl_bench.cli import main
from sdrl_bench.run.evaluate_saved import evaluate_saved
from sdrl_bench.run.video import render_size


@pytest.fixture(scope="module")
def rendering():
    try:
        env = sdrl_bench.make("grasp", render_mode="rgb_array", render_size=(240, 320))
        env.reset(seed=0)
        env.render()
    except Exception as err:  # no EGL/OSMesa on this machine
        pytest.skip(f"headless rendering unavailable: {err}")
    yield env
    env.close()


def _green(frame: np.ndarray) -> int:
    return int(((frame[..., 1] > 150) & (frame[..., 0] < 80) & (frame[..., 2] < 80)).sum())


def test_renders_show_no_visual_aid_sites(rendering):
    """robosuite's grip site draws a green line through every frame unless sites are hidden."""
    rendering.reset(seed=0)
    ours = rendering.render()
    renderer = rendering.unwrapped._renderer
    renderer.update_scene(rendering.unwrapped.sim.data, camera="frontview")  # sites shown
    assert _green(renderer.render()) > 10 * max(_green(ours), 1)


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_render_command_writes_a_small_video(rendering, tmp_path, capsys, suffix):
    path = tmp_path / f"look{suffix}"
    assert main(["render", "--task", "grasp", "--out", str(path)]) == 0
    assert f"video: {path}" in capsys.readouterr().out
    assert 0 < path.stat().st_size < 1_000_000  # one 200-step episode
    if suffix == ".mp4":
        import imageio_ffmpeg

        reader = imageio_ffmpeg.read_frames(str(path))
        meta = next(reader)
        assert meta["codec"] == "h264" and tuple(meta["size"]) == render_size(path)[::-1]
        assert sum(1 for _ in reader) == 201  # the reset frame and 200 steps
    else:
        assert path.read_bytes()[:6] == b"GIF89a"


@pytest.mark.parametrize(
    ("video", "pattern"),
    [("missing/v.mp4", "does not exist"), ("v.avi", "unknown extension '.avi'")],
)
def test_a_bad_video_path_fails_before_anything_else(tmp_path, video, pattern):
    """Checked first: even before the run folder is read (it does not exist here)."""
    out = tmp_path / "e.json"
    with pytest.raises(ValueError, match=pattern):
        evaluate_saved(tmp_path / "no-run", episodes=1, out=out, video=str(tmp_path / video))
    assert not out.exists()
