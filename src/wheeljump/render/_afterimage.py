"""A jump as a stroboscopic afterimage: chosen instants, fading poses along a time axis
and the path of the near wheel.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from wheeljump.errors import InputError
from wheeljump.files import atomic_path
from wheeljump.render._camera import project, robot_bounds, scene_bounds, side_camera
from wheeljump.render._checks import IMAGE_SUFFIXES, check_out, check_size
from wheeljump.render._gl import Offscreen
from wheeljump.render._scene import Episode, Recording, record, render_model

if TYPE_CHECKING:
    import mujoco

    from wheeljump.controller import ControllerConfig, JumpPlan
    from wheeljump.robot import RobotSpec
    from wheeljump.trajectory import Trajectory

PATH_RGB = (230, 110, 20)  # wheel-bottom path colour (0-255)
ROLLING_SPEED = 0.1  # m/s: an axle faster than this on average over the poses rolls them apart


def afterimage_times(tr: Trajectory, cfg: ControllerConfig | None = None, n: int = 12) -> np.ndarray:
    """``n`` instants (s) from the squat through the push and flight to the landing.

    Two in the squat, one in the push, most in the flight (lift-off and touchdown
    included), the deepest landing compression and the balanced end. Without a
    lift-off or touchdown (a failed jump) the instants are spread over the episode.
    """
    from wheeljump.controller import ControllerConfig

    cfg = cfg or ControllerConfig()
    ev, t = tr.events, tr.time
    if n < 6 or not {"push_start", "liftoff", "touchdown"} <= ev.keys():
        return np.linspace(min(cfg.settle_time, t[-1]), t[-1], max(n, 2))
    t_squat, t_push, t_lo, t_td = cfg.settle_time, ev["push_start"], ev["liftoff"], ev["touchdown"]
    t_end = min(ev.get("landed", t[-1]), t[-1])
    after = (t >= t_td) & (t <= t_end)
    t_low = float(t[after][np.argmin(tr.body_height[after])]) if after.any() else t_td
    flight = np.linspace(t_lo, t_td, n - 5)
    return np.array([t_squat, t_push, (t_push + t_lo) / 2, *flight, t_low, t_end])


def render_afterimage(
    spec: RobotSpec,
    plan: JumpPlan,
    cfg: ControllerConfig | None,
    out_path: str | Path,
    width: int = 1600,
    height: int = 800,
    n_poses: int = 12,
    spread: float | None = None,
    path: bool = True,
    first_alpha: float = 0.3,
    recording: Recording | None = None,
    episode: Episode | None = None,
) -> Path:
    """Simulate one jump and write a stroboscopic afterimage (png).

    The robot at ``n_poses`` instants (:func:`afterimage_times`) in one side view
    on a light background; earlier poses are fainter (opacity from
    ``first_alpha`` up to 1 for the last), later ones drawn over them. The
    recording's steps and obstacles are drawn with the floor, framed with the path.

    Args:
        spec, plan, cfg: the jump, as for :func:`sim.jump` (``cfg`` None: the plan's own).
        out_path: a ``.png`` file.
        width, height: image size (px).
        n_poses: how many instants (6 or more gives squat, push, flight and landing).
        spread: horizontal offset (m) from one pose to the next, a time axis that
            keeps an in-place jump legible; 0 overlays the poses where they were;
            None picks about half the robot's length, or 0 for a rolling jump (its
            axle faster than :data:`ROLLING_SPEED` on average: the poses at their
            true places along the path).
        path: draw the path of the near wheel's lowest point (offset like the poses).
        first_alpha: opacity of the earliest pose, in (0, 1].
        recording: an episode already simulated by :func:`record`.
        episode: simulate this episode rather than :func:`sim.jump` (see :func:`record`),
            e.g. a rolling jump onto a step, drawn on its ground.

    Returns:
        The path written.
    """
    import mujoco

    out = check_out(out_path, IMAGE_SUFFIXES)
    check_size(width, height)
    if not isinstance(n_poses, int) or not 2 <= n_poses <= 40:
        raise InputError(f"n_poses must be an integer in [2, 40], got {n_poses!r}")
    if not (0 < first_alpha <= 1):
        raise InputError(f"first_alpha must be in (0, 1], got {first_alpha}")
    if spread is not None and not (math.isfinite(spread) and 0 <= spread <= 2):
        raise InputError(f"spread must be in [0, 2] m, got {spread}")
    rec = recording or record(spec, plan, cfg, episode)
    tr = rec.trajectory
    times = afterimage_times(tr, cfg or plan.config, n_poses)
    idx = np.minimum(np.searchsorted(tr.time, times), len(tr.time) - 1)
    m = render_model(spec, width, height, rec.scene)
    d = mujoco.MjData(m)
    if spread is None and _rolling(tr, times):
        spread = 0.0
    elif spread is None:
        lo, hi = robot_bounds(m, d, iter(rec.qpos[idx[:1]]))
        spread = 0.5 * float(hi[0] - lo[0])
    offsets = spread * np.arange(len(idx))
    qpos = rec.qpos[idx].copy()
    qpos[:, 0] += offsets  # the free joint's x: slide each pose along the time axis
    lo, hi = scene_bounds(rec.scene, *robot_bounds(m, d, iter(qpos)))
    cam = side_camera(m, lo, hi, width, height)
    with Offscreen(m, width, height) as r:
        r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0  # shadows of ghosts would muddle
        r.option.geomgroup[0] = r.option.geomgroup[1] = 0  # floor, steps, obstacles and sky only
        d.qpos[:] = qpos[-1]
        mujoco.mj_forward(m, d)
        r.update(d, cam)
        canvas = r.rgb().astype(np.float32)
        r.option.geomgroup[0] = r.option.geomgroup[1] = 1
        alphas = np.linspace(first_alpha, 1.0, len(idx))
        for q, a in zip(qpos, alphas, strict=True):
            d.qpos[:] = q
            mujoco.mj_forward(m, d)
            r.update(d, cam)
            img = r.rgb().astype(np.float32)
            mask = _soften(r.robot_mask())[..., None] * a
            canvas = canvas * (1 - mask) + img * mask
        wheel_path = None
        if path:
            wheel_path = _wheel_path(m, d, rec, times, offsets, r.scene, width, height)
    img = np.clip(canvas + 0.5, 0, 255).astype(np.uint8)
    if wheel_path is not None:
        img = _draw_path(img, wheel_path)
    _write_png(out, img)
    return out


def _rolling(tr: Trajectory, times: np.ndarray) -> bool:
    """True if the axles roll faster than :data:`ROLLING_SPEED` (m/s) on average from the
    first to the last instant of ``times`` (s)."""
    axle = tr.axle_x.mean(axis=1)
    t0, t1 = float(times[0]), float(times[-1])
    if t1 <= t0:
        return False
    x0, x1 = np.interp([t0, t1], tr.time, axle)
    return abs(x1 - x0) / (t1 - t0) > ROLLING_SPEED


def _soften(mask: np.ndarray) -> np.ndarray:
    """A hard mask -> alpha in [0, 1] with one-pixel soft edges (3x3 box filter)."""
    a = np.pad(mask.astype(np.float32), 1, mode="edge")
    h, w = mask.shape
    total = np.zeros((h, w), dtype=np.float32)
    for i in range(3):
        for j in range(3):
            total += a[i : i + h, j : j + w]
    return total / 9.0


def _wheel_path(
    m: mujoco.MjModel,
    d: mujoco.MjData,
    rec: Recording,
    times: np.ndarray,
    offsets: np.ndarray,
    scene: mujoco.MjvScene,
    width: int,
    height: int,
) -> np.ndarray:
    """Pixels (n, 2) of the near (right, -y) wheel's lowest point, first to last pose.

    Reads the trajectory's ``axle_x`` and ``wheel_bottom``; the depth ``y`` is the
    wheel's in ``d`` (the last pose), as the wheels hardly move sideways.
    """
    from wheeljump import model

    tr = rec.trajectory
    near = model.SIDES.index("right")
    keep = (tr.time >= times[0]) & (tr.time <= times[-1])
    t = tr.time[keep]
    y = float(d.xpos[m.body("right_wheel").id, 1])
    pts = np.stack(
        [
            tr.axle_x[keep, near] + np.interp(t, times, offsets),
            np.full(len(t), y),
            tr.wheel_bottom[keep, near],
        ],
        axis=1,
    )
    return project(scene, pts, width, height)


def _draw_path(img: np.ndarray, pix: np.ndarray, scale: int = 3) -> np.ndarray:
    """Draw the polyline ``pix`` (px) over ``img``, anti-aliased by drawing at ``scale``x."""
    from PIL import Image, ImageDraw

    h, w = img.shape[:2]
    layer = Image.new("RGBA", (w * scale, h * scale), (0, 0, 0, 0))
    lw = max(1, round(w / 500)) * scale
    pts = [(float(u) * scale, float(v) * scale) for u, v in pix if np.isfinite(u) and np.isfinite(v)]
    if len(pts) >= 2:
        ImageDraw.Draw(layer).line(pts, fill=(*PATH_RGB, 220), width=lw, joint="curve")
    layer = layer.resize((w, h), Image.Resampling.LANCZOS)
    return np.asarray(Image.alpha_composite(Image.fromarray(img).convert("RGBA"), layer).convert("RGB"))


def _write_png(out: Path, img: np.ndarray) -> None:
    from PIL import Image

    with atomic_path(out) as tmp:
        Image.fromarray(img).save(tmp, format="PNG")
