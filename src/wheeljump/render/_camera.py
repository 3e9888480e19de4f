"""The camera: a fixed side view framed on the whole motion, or a named camera of the
model; and world points projected to pixels.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING

import numpy as np

from wheeljump.errors import InputError
from wheeljump.scene import FLAT, Scene, Step

if TYPE_CHECKING:
    import mujoco


CAMERA_ELEVATION = -6.0  # deg: a side view from a little above the floor
FRAME_MARGIN = 1.15  # framing: visible extent / extent of the motion
STEP_TOP_SHOWN = 0.2  # m of a step's top beyond its edge kept in the framing


def robot_bounds(
    m: mujoco.MjModel,
    d: mujoco.MjData,
    qpos: Iterator[np.ndarray],
) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) corners (m) of the box holding every visible robot geom over ``qpos``."""
    import mujoco

    robot = np.flatnonzero((np.asarray(m.geom_bodyid) != 0) & (np.asarray(m.geom_group) < 3))
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    r = np.asarray(m.geom_rbound)[robot, None]
    for q in qpos:
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        p = d.geom_xpos[robot]
        lo = np.minimum(lo, (p - r).min(axis=0))
        hi = np.maximum(hi, (p + r).max(axis=0))
    lo[2] = min(lo[2], 0.0)  # keep the floor in view
    return lo, hi


def scene_bounds(scene: Scene, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``lo``..``hi`` (m) grown to hold every obstacle whole and every step's edge, with
    :data:`STEP_TOP_SHOWN` m of its top (a step reaches far beyond any motion)."""
    lo, hi = lo.copy(), hi.copy()
    for f in scene.features:
        end = min(f.end, f.start + STEP_TOP_SHOWN) if isinstance(f, Step) else f.end
        lo[[0, 2]] = np.minimum(lo[[0, 2]], (f.start, 0.0))
        hi[[0, 2]] = np.maximum(hi[[0, 2]], (end, f.height))
    return lo, hi


def side_camera(
    m: mujoco.MjModel,
    lo: np.ndarray,
    hi: np.ndarray,
    width: int,
    height: int,
    elevation_deg: float = CAMERA_ELEVATION,
) -> mujoco.MjvCamera:
    """A fixed free camera on the -y side looking at +y, framing the box ``lo``..``hi`` (m)."""
    import mujoco

    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE.value
    centre = (lo + hi) / 2
    cam.lookat[:] = (centre[0], 0.0, centre[2])
    cam.azimuth, cam.elevation = 90.0, elevation_deg
    tan_half = math.tan(math.radians(m.vis.global_.fovy) / 2)
    half_w = FRAME_MARGIN * (hi[0] - lo[0]) / 2
    half_h = FRAME_MARGIN * (hi[2] - lo[2]) / 2
    cam.distance = max(half_h / tan_half, half_w / (tan_half * width / height)) - lo[1]
    return cam


def choose_camera(
    m: mujoco.MjModel,
    d: mujoco.MjData,
    name: str | None,
    qpos: Sequence[np.ndarray] | np.ndarray,
    width: int,
    height: int,
    scene: Scene = FLAT,
) -> mujoco.MjvCamera:
    """The model's camera ``name``, or (None) the side view framed on the robot over ``qpos``
    and on ``scene``'s steps and obstacles (:func:`scene_bounds`)."""
    import mujoco

    if name is None:
        step = max(1, len(qpos) // 400)
        lo, hi = scene_bounds(scene, *robot_bounds(m, d, iter(qpos[::step])))
        return side_camera(m, lo, hi, width, height)
    cam_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA.value, name)
    if cam_id < 0:
        names = [m.camera(i).name for i in range(m.ncam)]
        raise InputError(
            f"no camera {name!r} in the model; cameras: {', '.join(names) or 'none'} "
            f"(or none for the framed side view)"
        )
    cam = mujoco.MjvCamera()
    cam.type, cam.fixedcamid = mujoco.mjtCamera.mjCAMERA_FIXED.value, cam_id
    return cam


def project(scene: mujoco.MjvScene, points: np.ndarray, width: int, height: int) -> np.ndarray:
    """World points (n, 3) (m) -> pixel coordinates (n, 2) in the last rendered view."""
    import mujoco

    c = mujoco.mjv_averageCamera(scene.camera[0], scene.camera[1])  # the mono view of the two eyes
    fwd, up = np.asarray(c.forward, dtype=float), np.asarray(c.up, dtype=float)
    right = np.cross(fwd, up)
    rel = points - np.asarray(c.pos, dtype=float)
    depth = rel @ fwd
    xn = (rel @ right) * c.frustum_near / depth
    yn = (rel @ up) * c.frustum_near / depth
    half_w = c.frustum_width or (c.frustum_top - c.frustum_bottom) / 2 * width / height  # 0: by aspect
    u = (xn - (c.frustum_center - half_w)) / (2 * half_w) * width
    v = (c.frustum_top - yn) / (c.frustum_top - c.frustum_bottom) * height
    return np.stack([u, v], axis=1)
