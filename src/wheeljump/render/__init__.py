"""Offscreen rendering of one jump episode: a video (mp4, gif) and an afterimage (png).

Headless, CPU only. The OpenGL backend is MuJoCo's EGL context (Mesa's llvmpipe
renders on the CPU), or OSMesa where EGL cannot start; ``MUJOCO_GL`` set to
``egl``, ``osmesa`` or ``glfw`` overrides the choice. The GL context is owned
here rather than by ``mujoco.Renderer``, whose backend is fixed by ``MUJOCO_GL``
at the moment ``mujoco`` is first imported (usually long before this module),
so rendering works whatever imported MuJoCo first.

The scene is the simulated model with a render-only look: a light gradient sky
and a light floor, and the episode's steps and obstacles (``mujoco.MjSpec`` edits;
bodies and joints are untouched, so recorded ``qpos`` replay as they are). The
camera is a fixed side view framed on the whole motion and the steps' edges and
obstacles, or a named camera of the model. A rolling jump (onto a step, over an
obstacle) is recorded with ``record(..., episode=...)``.

One module a job: ``_gl`` (the backend and the offscreen context), ``_scene`` (the look
and the recorded episode), ``_camera``, ``_checks``, ``_video`` and ``_afterimage``.
"""

from wheeljump.render._afterimage import PATH_RGB, ROLLING_SPEED, afterimage_times, render_afterimage
from wheeljump.render._afterimage import _write_png as _write_png
from wheeljump.render._camera import (
    CAMERA_ELEVATION,
    FRAME_MARGIN,
    STEP_TOP_SHOWN,
    project,
    robot_bounds,
    scene_bounds,
    side_camera,
)
from wheeljump.render._checks import IMAGE_SUFFIXES, MAX_PIXELS, VIDEO_SUFFIXES
from wheeljump.render._gl import GL_BACKENDS, BackendError, Offscreen, gl_backend
from wheeljump.render._scene import (
    FLOOR_CHECK_SIZE,
    FLOOR_CHECKS,
    FOVY,
    LINK_RADIUS,
    LINK_RGBA,
    OBSTACLE_RGBA,
    SKY_HORIZON,
    SKY_TOP,
    STEP_RGBA,
    TERRAIN_SIDE_MARGIN,
    Episode,
    Recording,
    record,
    render_model,
)
from wheeljump.render._video import MAX_PLAYBACK, MIN_PLAYBACK, render_video

__all__ = [
    "CAMERA_ELEVATION",
    "FLOOR_CHECKS",
    "FLOOR_CHECK_SIZE",
    "FOVY",
    "FRAME_MARGIN",
    "GL_BACKENDS",
    "IMAGE_SUFFIXES",
    "LINK_RADIUS",
    "LINK_RGBA",
    "MAX_PIXELS",
    "MAX_PLAYBACK",
    "MIN_PLAYBACK",
    "OBSTACLE_RGBA",
    "PATH_RGB",
    "ROLLING_SPEED",
    "SKY_HORIZON",
    "SKY_TOP",
    "STEP_RGBA",
    "STEP_TOP_SHOWN",
    "TERRAIN_SIDE_MARGIN",
    "VIDEO_SUFFIXES",
    "BackendError",
    "Episode",
    "Recording",
    "afterimage_times",
    "gl_backend",
    "record",
    "render_afterimage",
    "render_model",
    "render_video",
    "scene_bounds",
]

# The helpers under the underscored names that tests of the rendering use
_Offscreen, _project, _robot_bounds, _side_camera = Offscreen, project, robot_bounds, side_camera
