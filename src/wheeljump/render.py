"""Offscreen rendering of one jump episode: a video (mp4, gif) and an afterimage (png).

Headless, CPU only. The OpenGL backend is MuJoCo's EGL context (Mesa's llvmpipe
renders on the CPU), or OSMesa where EGL cannot start; ``MUJOCO_GL`` set to
``egl``, ``osmesa`` or ``glfw`` overrides the choice. The GL context is owned
here rather than by ``mujoco.Renderer``, whose backend is fixed by ``MUJOCO_GL``
at the moment ``mujoco`` is first imported (usually long before this module),
so rendering works whatever imported MuJoCo first.

The scene is the simulated model with a render-only look: a light gradient sky
and a light floor (``mujoco.MjSpec`` edits; bodies and joints are untouched, so
recorded ``qpos`` replay as they are). The camera is a fixed side view framed
on the whole motion, or a named camera of the model.
"""

from __future__ import annotations

import functools
import importlib
import math
import os
import subprocess
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from wheeljump.errors import InputError
from wheeljump.files import atomic_path

if TYPE_CHECKING:
    import mujoco

    from wheeljump.controller import ControllerConfig, JumpPlan
    from wheeljump.robot import RobotSpec
    from wheeljump.trajectory import Trajectory

VIDEO_SUFFIXES = (".mp4", ".gif")
IMAGE_SUFFIXES = (".png",)
GL_BACKENDS = ("egl", "osmesa", "glfw")

SKY_TOP = (1.0, 1.0, 1.0)  # rgb of the gradient sky, zenith
SKY_HORIZON = (0.90, 0.92, 0.95)  # rgb at and below the horizon
FLOOR_CHECKS = ((0.91, 0.91, 0.91), (0.87, 0.87, 0.87))  # rgb of the floor's two checks
FLOOR_CHECK_SIZE = 0.25  # m
FOVY = 25.0  # deg, vertical field of view of the framed side view: little perspective
PATH_RGB = (230, 110, 20)  # wheel-bottom path colour (0-255)
LINK_RGBA = (0.42, 0.43, 0.48, 1.0)  # thigh and calf links: darker than the model's, to read
LINK_RADIUS = 0.011  # m, drawn thicker than the model's 8 mm (visual geoms, no mass)
CAMERA_ELEVATION = -6.0  # deg: a side view from a little above the floor
FRAME_MARGIN = 1.15  # framing: visible extent / extent of the motion
MAX_PIXELS = 4096  # per side of an image


class BackendError(InputError):
    """No OpenGL backend can render offscreen on this machine."""


# ---------------------------------------------------------------- GL backend
def _probe(backend: str) -> bool:
    """True if a ``backend`` GL context can be made current (tried in a child process).

    A child, because PyOpenGL binds its platform once per process: a failed EGL
    attempt here would leave no way to fall back to OSMesa.
    """
    code = f"from mujoco.{backend} import GLContext as C\nc = C(16, 16)\nc.make_current()\nc.free()\n"
    env = {**os.environ, "MUJOCO_GL": backend, "PYOPENGL_PLATFORM": backend}
    try:
        res = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, timeout=120, check=False
        )
    except (OSError, subprocess.TimeoutExpired):
        return False
    return res.returncode == 0


@functools.cache
def gl_backend() -> str:
    """The OpenGL backend used for rendering: ``MUJOCO_GL`` if set, else EGL, else OSMesa.

    Sets ``MUJOCO_GL`` to the choice when it was unset (so a later first import of
    ``mujoco`` agrees).

    Raises:
        BackendError: neither EGL nor OSMesa works (the message says what to install).
    """
    import ctypes.util

    name = os.environ.get("MUJOCO_GL", "").strip().lower()
    if name:
        if name not in GL_BACKENDS:
            raise BackendError(
                f"MUJOCO_GL={name!r} cannot render offscreen; use one of "
                f"{', '.join(GL_BACKENDS)} or leave it unset"
            )
        return name
    libs = {"egl": "EGL", "osmesa": "OSMesa"}
    for backend in ("egl", "osmesa"):
        if ctypes.util.find_library(libs[backend]) and _probe(backend):
            os.environ["MUJOCO_GL"] = backend
            return backend
    raise BackendError(
        "no headless OpenGL for rendering: install libegl1 and libgl1-mesa-dri "
        "(EGL) or libosmesa6 (OSMesa), e.g. with apt-get"
    )


class _Offscreen:
    """A headless GL context with MuJoCo's render context and scene for one model.

    Use as a context manager (``close`` frees the GL resources).
    """

    def __init__(self, model: mujoco.MjModel, width: int, height: int) -> None:
        import mujoco

        backend = gl_backend()
        try:
            ctx_cls = importlib.import_module(f"mujoco.{backend}").GLContext
            self._gl = ctx_cls(width, height)
            self._gl.make_current()
        except Exception as e:  # a broken driver: say which backend, in one line
            raise BackendError(
                f"cannot start the {backend} OpenGL backend "
                f"({type(e).__name__}: {e}); try MUJOCO_GL=osmesa or egl"
            ) from None
        self.model = model
        self._mjr = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100.value)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._mjr)
        self.scene = mujoco.MjvScene(model, maxgeom=1000)
        self.option = mujoco.MjvOption()
        self.option.sitegroup[:] = 0  # sites (imu, touch) are not part of the look
        self.rect = mujoco.MjrRect(0, 0, width, height)
        self._buf = np.empty((height, width, 3), dtype=np.uint8)
        self._robot_geom = np.asarray(model.geom_bodyid) != 0  # geoms not on the world body

    def __enter__(self) -> _Offscreen:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        if self._mjr is not None:
            self._gl.make_current()
            self._mjr.free()
            self._mjr = None
            self._gl.free()

    def update(self, data: mujoco.MjData, camera: mujoco.MjvCamera) -> None:
        import mujoco

        mujoco.mjv_updateScene(
            self.model, data, self.option, None, camera, mujoco.mjtCatBit.mjCAT_ALL.value, self.scene
        )

    def _read(self) -> np.ndarray:
        import mujoco

        mujoco.mjr_render(self.rect, self.scene, self._mjr)
        mujoco.mjr_readPixels(self._buf, None, self.rect, self._mjr)
        return np.flipud(self._buf).copy()  # GL's rows run bottom-up

    def rgb(self) -> np.ndarray:
        """The updated scene as an (height, width, 3) uint8 image."""
        return self._read()

    def robot_mask(self) -> np.ndarray:
        """(height, width) bool: pixels showing a geom of the robot (segmentation pass)."""
        import mujoco

        flags = self.scene.flags
        seg, idc = mujoco.mjtRndFlag.mjRND_SEGMENT, mujoco.mjtRndFlag.mjRND_IDCOLOR
        flags[seg] = flags[idc] = 1
        try:
            img = self._read().astype(np.int64)
        finally:
            flags[seg] = flags[idc] = 0
        segid = img[..., 0] + (img[..., 1] << 8) + (img[..., 2] << 16) - 1  # -1: background
        n = self.scene.ngeom
        is_robot = np.zeros(n + 1, dtype=bool)  # last entry: background and anything unknown
        geom_obj = int(mujoco.mjtObj.mjOBJ_GEOM)
        for i in range(n):
            g = self.scene.geoms[i]
            if g.objtype == geom_obj and 0 <= g.objid < len(self._robot_geom):
                is_robot[g.segid if g.segid >= 0 else n] = self._robot_geom[g.objid]
        segid[(segid < 0) | (segid >= n)] = n
        return is_robot[segid]


# ---------------------------------------------------------------- scene and episode
def render_model(spec: RobotSpec, width: int, height: int) -> mujoco.MjModel:
    """The robot's model with the render look (sky, light floor) and a framebuffer of at least
    ``width`` x ``height`` pixels; same bodies, joints and ``qpos`` layout as :func:`model.build`."""
    import mujoco

    from wheeljump import model

    s = mujoco.MjSpec.from_string(model.mjcf(spec))
    s.visual.global_.offwidth = max(int(s.visual.global_.offwidth), width)
    s.visual.global_.offheight = max(int(s.visual.global_.offheight), height)
    s.add_texture(
        name="render_sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=list(SKY_TOP),
        rgb2=list(SKY_HORIZON),
        width=256,
        height=256,
    )
    grid = s.texture("grid")
    grid.rgb1, grid.rgb2 = list(FLOOR_CHECKS[0]), list(FLOOR_CHECKS[1])
    floor = s.geom("floor")
    mat = s.material("grid")
    mat.reflectance = 0.0
    mat.texrepeat = [2 * floor.size[0] / (2 * FLOOR_CHECK_SIZE)] * 2  # a texture holds 2x2 checks
    s.visual.global_.fovy = FOVY
    floor.group = 2  # apart from the robot's group-0 geoms: hideable on its own
    for side in model.SIDES:
        for link in ("thigh", "calf"):
            g = s.geom(f"{side}_{link}_link")
            g.rgba, g.size[0] = list(LINK_RGBA), LINK_RADIUS
    s.visual.headlight.ambient = [0.35, 0.35, 0.35]
    return s.compile()


@dataclass
class Recording:
    """One simulated jump: its Trajectory and the ``qpos`` after every physics step.

    ``qpos[k]`` is the state at ``trajectory.time[k]`` (one row per step).
    """

    trajectory: Trajectory
    qpos: np.ndarray  # (steps, nq)

    @property
    def time(self) -> np.ndarray:
        """s, one per row of ``qpos``."""
        return self.trajectory.time


def record(spec: RobotSpec, plan: JumpPlan, cfg: ControllerConfig | None = None) -> Recording:
    """Simulate one jump (:func:`sim.jump`) keeping the full state of every step."""
    from wheeljump import sim

    rows: list[np.ndarray] = []
    tr = sim.jump(spec, plan, cfg, on_step=lambda d: rows.append(d.qpos.copy()))
    return Recording(tr, np.array(rows).reshape(len(rows), -1))


def _robot_bounds(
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


def _side_camera(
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


def _camera(
    m: mujoco.MjModel,
    d: mujoco.MjData,
    name: str | None,
    qpos: Sequence[np.ndarray] | np.ndarray,
    width: int,
    height: int,
) -> mujoco.MjvCamera:
    import mujoco

    if name is None:
        step = max(1, len(qpos) // 400)
        lo, hi = _robot_bounds(m, d, iter(qpos[::step]))
        return _side_camera(m, lo, hi, width, height)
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


def _project(scene: mujoco.MjvScene, points: np.ndarray, width: int, height: int) -> np.ndarray:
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


# ---------------------------------------------------------------- checks and files
def _check_out(out_path: str | Path, suffixes: tuple[str, ...]) -> Path:
    p = Path(out_path)
    if p.suffix.lower() not in suffixes:
        raise InputError(f"output file must end in {' or '.join(suffixes)}, got {str(p)!r}")
    return p


def _check_size(width: int, height: int, even: bool = False) -> None:
    for name, v in (("width", width), ("height", height)):
        if not isinstance(v, int) or not (16 <= v <= MAX_PIXELS):
            raise InputError(f"image {name} must be an integer in [16, {MAX_PIXELS}] px, got {v!r}")
        if even and v % 2:
            raise InputError(f"mp4 needs an even image {name}, got {v} px")


# ---------------------------------------------------------------- video
def _caption(img: np.ndarray, text: str) -> np.ndarray:
    from PIL import Image, ImageDraw, ImageFont

    im = Image.fromarray(img)
    size = max(10, img.shape[0] // 24)
    try:
        font: Any = ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1 has one bitmap size
        font = ImageFont.load_default()
    ImageDraw.Draw(im).text((size // 2, size // 2), text, fill=(40, 40, 40), font=font)
    return np.asarray(im)


def render_video(
    spec: RobotSpec,
    plan: JumpPlan,
    cfg: ControllerConfig | None,
    out_path: str | Path,
    fps: int = 30,
    width: int = 640,
    height: int = 480,
    speed: float = 1.0,
    camera: str | None = None,
    caption: bool = True,
    recording: Recording | None = None,
) -> Path:
    """Simulate one jump and write it as a video: ``.mp4`` (H.264) or ``.gif``.

    Args:
        spec, plan, cfg: the jump, as for :func:`sim.jump` (``cfg`` None: the plan's own).
        out_path: the file; its suffix picks the format.
        fps: frames per second of the file.
        width, height: frame size (px).
        speed: playback rate: 1 is real time, 0.25 a four-times slow motion.
        camera: a camera of the model by name, or None for a fixed side view framed on
            the whole motion.
        caption: write the time (s) and the controller's phase on each frame.
        recording: an episode already simulated by :func:`record` (then spec, plan and
            cfg only name the robot).

    Returns:
        The path written.
    """
    import mujoco

    from wheeljump.trajectory import PHASE_NAMES

    out = _check_out(out_path, VIDEO_SUFFIXES)
    _check_size(width, height, even=out.suffix.lower() == ".mp4")
    if not isinstance(fps, int) or not 1 <= fps <= 240:
        raise InputError(f"fps must be an integer in [1, 240], got {fps!r}")
    if not (math.isfinite(speed) and 0.01 <= speed <= 100):
        raise InputError(f"speed must be a playback rate in [0.01, 100], got {speed}")
    rec = recording or record(spec, plan, cfg)
    m = render_model(spec, width, height)
    d = mujoco.MjData(m)
    cam = _camera(m, d, camera, rec.qpos, width, height)
    t = rec.time
    frame_times = np.arange(t[0], t[-1] + 1e-9, speed / fps)
    idx = np.minimum(np.searchsorted(t, frame_times), len(t) - 1)
    frames = []
    with _Offscreen(m, width, height) as r:
        for k in idx:
            d.qpos[:] = rec.qpos[k]
            mujoco.mj_forward(m, d)
            r.update(d, cam)
            img = r.rgb()
            if caption:
                phase = PHASE_NAMES[int(rec.trajectory.phase[k])]
                img = _caption(img, f"t = {t[k]:.2f} s   {phase}")
            frames.append(img)
    _write_video(out, frames, fps)
    return out


def _write_video(out: Path, frames: list[np.ndarray], fps: int) -> None:
    if out.suffix.lower() == ".gif":
        from PIL import Image

        ims = [Image.fromarray(f).quantize(colors=128, method=Image.Quantize.MEDIANCUT) for f in frames]
        with atomic_path(out) as tmp:
            ims[0].save(
                tmp,
                format="GIF",
                save_all=True,
                append_images=ims[1:],
                duration=round(1000 / fps),
                loop=0,
                optimize=False,
            )
        return
    try:
        import imageio.v2 as imageio
        import imageio_ffmpeg  # noqa: F401  (the ffmpeg binary imageio's writer needs)
    except ImportError:
        raise InputError(
            "mp4 needs the packages imageio and imageio-ffmpeg "
            "(pip install imageio imageio-ffmpeg); .gif needs neither"
        ) from None
    with atomic_path(out) as tmp:
        w = imageio.get_writer(
            tmp,
            format="FFMPEG",
            mode="I",
            fps=fps,
            codec="libx264",
            pixelformat="yuv420p",
            quality=8,
            macro_block_size=1,
            ffmpeg_log_level="error",
        )
        try:
            for f in frames:
                w.append_data(f)
        finally:
            w.close()


# ---------------------------------------------------------------- afterimage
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
) -> Path:
    """Simulate one jump and write a stroboscopic afterimage (png).

    The robot at ``n_poses`` instants (:func:`afterimage_times`) in one side view
    on a light background; earlier poses are fainter (opacity from
    ``first_alpha`` up to 1 for the last), later ones drawn over them.

    Args:
        spec, plan, cfg: the jump, as for :func:`sim.jump` (``cfg`` None: the plan's own).
        out_path: a ``.png`` file.
        width, height: image size (px).
        n_poses: how many instants (6 or more gives squat, push, flight and landing).
        spread: horizontal offset (m) from one pose to the next, a time axis that
            keeps an in-place jump legible; 0 overlays the poses where they were;
            None picks about half the robot's length.
        path: draw the path of the near wheel's lowest point (offset like the poses).
        first_alpha: opacity of the earliest pose, in (0, 1].
        recording: an episode already simulated by :func:`record`.

    Returns:
        The path written.
    """
    import mujoco

    out = _check_out(out_path, IMAGE_SUFFIXES)
    _check_size(width, height)
    if not isinstance(n_poses, int) or not 2 <= n_poses <= 40:
        raise InputError(f"n_poses must be an integer in [2, 40], got {n_poses!r}")
    if not (0 < first_alpha <= 1):
        raise InputError(f"first_alpha must be in (0, 1], got {first_alpha}")
    if spread is not None and not (math.isfinite(spread) and 0 <= spread <= 2):
        raise InputError(f"spread must be in [0, 2] m, got {spread}")
    rec = recording or record(spec, plan, cfg)
    tr = rec.trajectory
    times = afterimage_times(tr, cfg or plan.config, n_poses)
    idx = np.minimum(np.searchsorted(tr.time, times), len(tr.time) - 1)
    m = render_model(spec, width, height)
    d = mujoco.MjData(m)
    if spread is None:
        lo, hi = _robot_bounds(m, d, iter(rec.qpos[idx[:1]]))
        spread = 0.5 * float(hi[0] - lo[0])
    offsets = spread * np.arange(len(idx))
    qpos = rec.qpos[idx].copy()
    qpos[:, 0] += offsets  # the free joint's x: slide each pose along the time axis
    lo, hi = _robot_bounds(m, d, iter(qpos))
    cam = _side_camera(m, lo, hi, width, height)
    with _Offscreen(m, width, height) as r:
        r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0  # shadows of ghosts would muddle
        r.option.geomgroup[0] = r.option.geomgroup[1] = 0  # floor and sky only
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
    return _project(scene, pts, width, height)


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
