"""Animation frames and stills of a drop, rendered headless; the viewer without a display."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from mjgear.present.animation import animate, frame_data, peak_load_still
from mjgear.cli import main


def _not_blank(image: np.ndarray) -> bool:
    # a drawing has structure: many distinct colours and a spread of intensities
    flat = image.reshape(-1, image.shape[-1])[:, :3]
    return flat.std() > 10 and np.unique(flat, axis=0).shape[0] > 50


@pytest.mark.slow
@pytest.mark.parametrize("renderer", ["matplotlib", "mujoco"])
def test_frames_render_headless(reference_drop, tmp_path, renderer):
    try:
        data, used = frame_data(reference_drop, np.array([0, 200, 400]), renderer=renderer)
    except RuntimeError as error:  # no OpenGL backend on this machine: the fallback is tested
        pytest.skip(str(error))
    assert used == renderer and len(data) == 3
    if renderer == "mujoco":
        front, side = data[1]["images"]
        assert front.shape == (400, 640, 3) and side.shape == (400, 640, 3)
        assert _not_blank(front) and _not_blank(side)
    still = peak_load_still(reference_drop, tmp_path / "peak.png", renderer=renderer)
    image = np.asarray(Image.open(still))
    assert image.shape[0] > 300 and image.shape[1] > 600
    assert _not_blank(image)


@pytest.mark.slow
def test_animation_gif_has_the_frames(reference_drop, tmp_path):
    calls = []
    info = animate(reference_drop, tmp_path / "drop.gif", n_frames=6, renderer="matplotlib",
                   progress=lambda stage, done, total: calls.append((stage, done, total)))
    # progress: the half-model drop run again whole, then each frame written, in order
    assert calls == [("full model", 0, 1), ("full model", 1, 1)] + [("writing", k, 6) for k in range(1, 7)]
    gif = Image.open(info.path)
    assert gif.n_frames == 6
    assert gif.size == (960, 528)  # 12 × 6.6 in at 80 dpi
    frames = []
    for k in range(gif.n_frames):
        gif.seek(k)
        frames.append(np.asarray(gif.convert("RGB")))
    assert all(_not_blank(f) for f in frames)
    assert not np.array_equal(frames[0], frames[-1])  # the time marker (and the gear) moved


def test_bad_animation_output(tmp_path):
    from mjgear.present.plots import write_animation

    with pytest.raises(ValueError, match=r"output must end in \.gif or \.mp4; got 'drop\.avi'"):
        write_animation([], tmp_path / "drop.avi", fps=10, max_strain=0.01)


def test_view_without_display_says_so(monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    assert main(["view"], out=io.StringIO()) == 1
    assert "no display" in capsys.readouterr().err


def test_progress_lines_in_a_log(capsys):
    """Not a terminal (a log, CI): a line as a stage starts and at each quarter, not per frame."""
    from mjgear.cli import _Progress

    progress = _Progress("animate")
    progress.in_place = False
    for done in range(1, 91):
        progress("writing", done, 90)
    lines = capsys.readouterr().err.splitlines()
    assert lines == ["mjgear animate: writing 1/90", "mjgear animate: writing 23/90", "mjgear animate: writing 45/90",
                     "mjgear animate: writing 68/90", "mjgear animate: writing 90/90"]


@pytest.mark.slow
def test_without_a_display_or_mujoco_gl_a_report_falls_back_instead_of_aborting(tmp_path):
    """``import mjgear`` sets no MUJOCO_GL, so a Python user without a display gets MuJoCo on
    GLFW, whose renderer aborts the process (it is not an exception). The report's still is
    then drawn with matplotlib, and the renderer says why it was not tried."""
    import os
    import subprocess
    import sys

    code = ("import mjgear; from mjgear.present.render import offscreen_unavailable; "
            "from mjgear.present.report import save_report; "
            "r = mjgear.drop(mjgear.GearDesign(), mjgear.DropCase(unload=False)); "
            "print(offscreen_unavailable()); "
            f"print(sorted(p.name for p in save_report(r, {str(tmp_path)!r})))")
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY", "WAYLAND_DISPLAY")}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    why, files = done.stdout.strip().splitlines()[-2:]
    assert "GLFW" in why and "display" in why
    assert "peak_load.png" in files
    assert _not_blank(np.asarray(Image.open(tmp_path / "peak_load.png")))
