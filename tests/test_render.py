"""Headless rendering: a tiny afterimage and short videos, written and not blank.

No skip when OpenGL is missing: CI must render (``.ci/run`` installs Mesa's EGL
and OSMesa), so a missing backend fails here.
"""

import os
import subprocess
import sys

import mujoco
import numpy as np
import pytest
from PIL import Image

from wheeljump import plans, render, robot
from wheeljump.errors import InputError

SPEC = robot.RobotSpec()
PLAN = plans.wjbd_plan(SPEC, 0.3)


@pytest.fixture(scope="module")
def rec():
    return render.record(SPEC, PLAN)


def _not_blank(img: np.ndarray) -> None:
    assert img.std() > 10.0  # not one flat colour
    r, g, b = (img[..., i].astype(int) for i in range(3))
    assert ((b - r) > 40).sum() > 20  # the blue body is in the picture


@pytest.mark.slow
def test_with_mujoco_gl_unset_a_working_headless_backend_is_chosen_and_exported():
    """A fresh process without MUJOCO_GL: EGL or OSMesa is chosen, MUJOCO_GL is set to it
    (so a later ``import mujoco`` agrees) and a context of that backend works in the process."""
    code = (
        "import os\n"
        "from wheeljump import render\n"
        "b = render.gl_backend()\n"
        "import importlib\n"
        "c = importlib.import_module('mujoco.' + b).GLContext(16, 16)\n"
        "c.make_current(); c.free()\n"
        "print(b, os.environ['MUJOCO_GL'])\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    res = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300, check=False
    )
    assert res.returncode == 0, res.stderr
    chosen, exported = res.stdout.split()
    assert chosen in ("egl", "osmesa") and exported == chosen


def test_mujoco_gl_is_honoured_and_checked(monkeypatch):
    choose = render.gl_backend.__wrapped__  # the uncached choice
    monkeypatch.setenv("MUJOCO_GL", " OSMesa ")
    assert choose() == "osmesa"
    monkeypatch.setenv("MUJOCO_GL", "glx")
    with pytest.raises(
        render.BackendError,
        match=r"MUJOCO_GL='glx' cannot render offscreen; use one "
        r"of egl, osmesa, glfw",
    ):
        choose()


def test_afterimage_png(tmp_path, rec):
    out = render.render_afterimage(
        SPEC, PLAN, None, tmp_path / "a.png", width=160, height=120, n_poses=6, recording=rec
    )
    im = Image.open(out)
    assert im.format == "PNG" and im.size == (160, 120)
    img = np.asarray(im.convert("RGB"))
    _not_blank(img)
    path = img[..., 0].astype(int) - img[..., 2] > 100  # the orange wheel-bottom path
    assert path.sum() > 20


def test_afterimage_times_cover_squat_flight_and_landing(rec):
    tr = rec.trajectory
    t = render.afterimage_times(tr, n=12)
    assert len(t) == 12 and np.all(np.diff(t) >= 0)
    ev = tr.events
    assert t[0] < ev["push_start"] <= t[2] < ev["liftoff"]
    assert sum(ev["liftoff"] <= x <= ev["touchdown"] for x in t) >= 6
    assert t[-1] > ev["touchdown"]


def test_gif_and_mp4(tmp_path, rec):
    gif = render.render_video(
        SPEC, PLAN, None, tmp_path / "j.gif", fps=10, width=96, height=64, speed=2.0, recording=rec
    )
    im = Image.open(gif)
    assert im.format == "GIF" and im.size == (96, 64)
    n = getattr(im, "n_frames", 1)
    duration = rec.time[-1] - rec.time[0]
    assert abs(n - (duration / 2.0 * 10 + 1)) <= 1  # frames = playback time x fps
    im.seek(n // 2)
    _not_blank(np.asarray(im.convert("RGB")))
    mp4 = render.render_video(
        SPEC,
        PLAN,
        None,
        tmp_path / "j.mp4",
        fps=10,
        width=96,
        height=64,
        speed=4.0,
        caption=False,
        recording=rec,
    )
    assert mp4.stat().st_size > 1000
    assert mp4.read_bytes()[4:8] == b"ftyp"  # an MP4 container


def test_projection_lands_on_the_rendered_robot():
    m = render.render_model(SPEC, 160, 120)
    d = mujoco.MjData(m)
    d.qpos[2] = 0.5
    mujoco.mj_forward(m, d)
    lo, hi = render._robot_bounds(m, d, iter([d.qpos.copy()]))
    cam = render._side_camera(m, lo, hi, 160, 120)
    with render._Offscreen(m, 160, 120) as r:
        r.update(d, cam)
        mask = r.robot_mask()
        u, v = render._project(r.scene, d.xpos[[m.body("base").id]], 160, 120)[0]
    assert mask[int(v), int(u)]  # the body's centre projects onto the body's pixels
    assert 0.01 < mask.mean() < 0.5


@pytest.mark.parametrize("name", ["x.avi", "x.png"])
def test_video_rejects_a_bad_suffix_in_one_line(tmp_path, name):
    with pytest.raises(InputError, match=r"\.mp4 or \.gif"):
        render.render_video(SPEC, PLAN, None, tmp_path / name)


def test_afterimage_rejects_a_bad_suffix(tmp_path):
    with pytest.raises(InputError, match=r"\.png"):
        render.render_afterimage(SPEC, PLAN, None, tmp_path / "a.jpg")


def test_cli_render_names_the_valid_suffixes():
    from click.testing import CliRunner

    from wheeljump import cli

    res = CliRunner().invoke(cli.cli, ["render", "--height", "0.3", "--out", "jump.avi"])
    assert isinstance(res.exception, InputError)
    assert ".mp4, .gif, .png" in str(res.exception) and "\n" not in str(res.exception)
