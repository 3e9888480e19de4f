"""Headless rendering: a tiny afterimage and short videos, written and not blank.

No skip when OpenGL is missing: CI must render (``.ci/run`` installs Mesa's EGL
and OSMesa), so a missing backend fails here.
"""

import os
import subprocess
import sys
from dataclasses import replace

import mujoco
import numpy as np
import pytest
from PIL import Image

from wheeljump import model, moving, plans, reach, render, report, robot
from wheeljump import scene as scene_mod
from wheeljump.crossing import jump_over
from wheeljump.errors import InputError

SPEC = robot.RobotSpec()
PLAN = plans.wjbd_plan(SPEC, 0.3)
STEP = scene_mod.Scene(steps=(scene_mod.Step(0.25, 1.0),))  # the rolling jump's: 0.25 m up, 1 m ahead
STEP_SPEED, STEP_MARGIN = 1.0, 0.03  # m/s, m
SPEC_NQ = 7 + 3 * 2  # free joint, then hip, knee and wheel on each side


@pytest.fixture(scope="module")
def rec():
    return render.record(SPEC, PLAN)


@pytest.fixture(scope="module")
def step_rec():
    """A jump onto STEP while rolling at STEP_SPEED, recorded (as `render --speed 1 --step 0.25@1`)."""
    crossing = moving.first_crossing(STEP, STEP_SPEED, STEP_MARGIN, SPEC.gravity, SPEC.wheel.radius)
    assert crossing is not None
    top = reach.reachable_max(SPEC)

    def episode(on_step):
        return jump_over(
            SPEC, lambda h: plans.wjbd_plan(SPEC, h), STEP_SPEED, STEP, crossing, top, on_step=on_step
        )[0]

    return render.record(SPEC, plans.wjbd_plan(SPEC, crossing.clearance), episode=episode)


def _step_pixels(img: np.ndarray) -> np.ndarray:
    """(h, w) bool: the step's sage green (render.STEP_RGBA, lit), unlike floor, sky, robot, path."""
    r, g, b = (img[..., i].astype(int) for i in range(3))
    return (g - r > 15) & (g - b > 25)


def _path_pixels(img: np.ndarray) -> np.ndarray:
    """(h, w) bool: the orange wheel-bottom path (render.PATH_RGB)."""
    return img[..., 0].astype(int) - img[..., 2] > 100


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
        SPEC, PLAN, None, tmp_path / "j.gif", fps=10, width=96, height=64, playback=2.0, recording=rec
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
        playback=4.0,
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


def test_the_render_model_holds_the_scene_geoms_drawn_with_the_floor():
    sc = scene_mod.Scene(steps=(scene_mod.Step(0.25, 1.0),), obstacles=(scene_mod.Obstacle(0.1, 0.5, 0.1),))
    m = render.render_model(SPEC, 160, 120, sc)
    flat = render.render_model(SPEC, 160, 120)
    assert m.nq == flat.nq and m.nbody == flat.nbody  # recorded qpos replay on it
    assert m.ngeom == flat.ngeom + 2
    obstacle, step = m.geom(f"{model.TERRAIN_PREFIX}0"), m.geom(f"{model.TERRAIN_PREFIX}1")  # nearest first
    floor = m.geom("floor")
    for g in (obstacle, step):
        assert g.bodyid[0] == 0 and g.group[0] == floor.group[0]  # on the world, shown with the floor
        assert g.size[1] < model.TERRAIN_WIDTH / 2  # narrowed to the robot's track: the camera stays out
    np.testing.assert_allclose(step.rgba, render.STEP_RGBA, atol=1e-6)
    np.testing.assert_allclose(obstacle.rgba, render.OBSTACLE_RGBA, atol=1e-6)
    np.testing.assert_allclose(step.pos[[0, 2]], [1.0 + scene_mod.STEP_LENGTH / 2, 0.125])
    np.testing.assert_allclose(obstacle.size[[0, 2]], [0.05, 0.05])
    assert all(not flat.geom(i).name.startswith(model.TERRAIN_PREFIX) for i in range(flat.ngeom))


def test_scene_bounds_hold_an_obstacle_and_a_step_edge_not_the_whole_step():
    sc = scene_mod.Scene(steps=(scene_mod.Step(0.25, 3.0),), obstacles=(scene_mod.Obstacle(0.6, 1.0, 0.2),))
    lo, hi = render.scene_bounds(sc, np.array([-0.2, -0.2, 0.0]), np.array([0.5, 0.2, 0.5]))
    np.testing.assert_allclose(lo, [-0.2, -0.2, 0.0])
    np.testing.assert_allclose(hi, [3.0 + render.STEP_TOP_SHOWN, 0.2, 0.6])


def test_a_rolling_step_jump_records_the_final_episode_on_its_scene(step_rec):
    tr = step_rec.trajectory
    assert step_rec.qpos.shape == (len(tr.time), SPEC_NQ)
    assert step_rec.scene == STEP
    assert tr.wheel_bottom[-1].min() == pytest.approx(0.25, abs=0.01)  # it ends on the step
    np.testing.assert_allclose(step_rec.qpos[-1, 0], tr.body_x[-1], atol=0.05)  # rows are the episode's


def test_the_afterimage_of_a_rolling_step_jump_shows_the_step_and_the_path_onto_it(tmp_path, step_rec):
    size = {"width": 240, "height": 120, "n_poses": 8}
    out = render.render_afterimage(SPEC, PLAN, None, tmp_path / "s.png", recording=step_rec, **size)
    img = np.asarray(Image.open(out).convert("RGB"))
    _not_blank(img)
    step, path = _step_pixels(img), _path_pixels(img)
    assert step.mean() > 0.03  # the step's face and top fill a part of the picture
    cols, rows = np.flatnonzero(step.any(axis=0)), np.flatnonzero(step.any(axis=1))
    assert rows.min() > img.shape[0] / 3  # low in the picture, not the sky
    pv, pu = np.nonzero(path)
    assert pu.min() < cols.min() < pu.max()  # the step's edge lies along the framed path
    start, end = pv[pu < pu.min() + 5], pv[pu > pu.max() - 5]
    assert end.mean() < start.mean() - 10  # the path ends higher than it starts: on the step
    # the default spread of a rolling jump is 0: poses at their true places
    again = render.render_afterimage(
        SPEC, PLAN, None, tmp_path / "s0.png", recording=step_rec, spread=0.0, **size
    )
    assert again.read_bytes() == out.read_bytes()
    # the same episode drawn without its scene: no step colour (the test sees a missing step)
    bare = render.Recording(replace(step_rec.trajectory, scene={}), step_rec.qpos)
    flat = render.render_afterimage(SPEC, PLAN, None, tmp_path / "f.png", recording=bare, **size)
    assert _step_pixels(np.asarray(Image.open(flat).convert("RGB"))).mean() < 0.001


def test_an_in_place_jump_keeps_its_default_spread(tmp_path, rec):
    size = {"width": 160, "height": 80, "n_poses": 6}
    a = render.render_afterimage(SPEC, PLAN, None, tmp_path / "a.png", recording=rec, **size)
    b = render.render_afterimage(SPEC, PLAN, None, tmp_path / "b.png", recording=rec, spread=0.0, **size)
    assert a.read_bytes() != b.read_bytes()


def test_a_video_of_a_rolling_step_jump_frames_the_step(tmp_path, step_rec):
    gif = render.render_video(
        SPEC, PLAN, None, tmp_path / "s.gif", fps=5, width=96, height=64, playback=2.0, recording=step_rec
    )
    im = Image.open(gif)
    for k in (0, im.n_frames - 1):  # the step is in view from the first frame to the last
        im.seek(k)
        assert _step_pixels(np.asarray(im.convert("RGB"))).mean() > 0.02


def test_the_trajectory_plot_has_a_wheel_path_panel_only_with_a_scene(tmp_path, rec, step_rec):
    from matplotlib.patches import Rectangle

    def path_axes(fig):
        return [ax for ax in fig.get_axes() if ax.get_title(loc="left") == "wheel path"]

    flat = report.trajectory_figure(rec.trajectory)
    assert len(flat.get_axes()) == 3 and not path_axes(flat)
    fig = report.trajectory_figure(step_rec.trajectory)
    (ax,) = path_axes(fig)
    assert len(fig.get_axes()) == 4
    (box,) = [p for p in ax.patches if isinstance(p, Rectangle)]
    assert box.get_x() == 1.0 and box.get_height() == 0.25  # the step, filled, in metres
    assert box.get_x() + box.get_width() <= ax.get_xlim()[1] + 1e-9
    line = ax.get_lines()[1]  # after the floor's line
    tr = step_rec.trajectory
    np.testing.assert_allclose(line.get_xdata(), tr.axle_x.mean(axis=1))
    np.testing.assert_allclose(line.get_ydata(), tr.wheel_bottom.min(axis=1))
    assert ax.get_aspect() == 1.0
    out = tmp_path / "p.png"
    report.plot_trajectory(step_rec.trajectory, out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_renders_a_rolling_step_jump(tmp_path):
    from click.testing import CliRunner

    from wheeljump import cli

    out = tmp_path / "s.gif"
    args = ["render", "--speed", "1.0", "--step", "0.25@1.0", "--out", str(out), "--size", "64x48"]
    res = CliRunner().invoke(cli.cli, [*args, "--fps", "4", "--playback", "4"])
    assert res.exit_code == 0, res.output
    assert res.output.startswith(f"wrote {out} (")
    im = Image.open(out)
    im.seek(im.n_frames - 1)
    assert _step_pixels(np.asarray(im.convert("RGB"))).mean() > 0.02
