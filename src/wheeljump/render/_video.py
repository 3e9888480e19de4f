"""A jump as a video: frames at a playback rate, captioned, written as mp4 or gif."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from wheeljump.errors import InputError
from wheeljump.files import atomic_path
from wheeljump.render._camera import choose_camera
from wheeljump.render._checks import VIDEO_SUFFIXES, check_out, check_size
from wheeljump.render._gl import Offscreen
from wheeljump.render._scene import Episode, Recording, record, render_model

if TYPE_CHECKING:
    from wheeljump.controller import ControllerConfig, JumpPlan
    from wheeljump.robot import RobotSpec


MIN_PLAYBACK, MAX_PLAYBACK = 0.01, 100.0  # playback rates (1: real time)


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
    playback: float = 1.0,
    camera: str | None = None,
    caption: bool = True,
    recording: Recording | None = None,
    episode: Episode | None = None,
) -> Path:
    """Simulate one jump and write it as a video: ``.mp4`` (H.264) or ``.gif``.

    Args:
        spec, plan, cfg: the jump, as for :func:`sim.jump` (``cfg`` None: the plan's own).
        out_path: the file; its suffix picks the format.
        fps: frames per second of the file.
        width, height: frame size (px).
        playback: playback rate: 1 is real time, 0.25 a four-times slow motion.
        camera: a camera of the model by name, or None for a fixed side view framed on
            the whole motion and the recording's steps and obstacles.
        caption: write the time (s) and the controller's phase on each frame.
        recording: an episode already simulated by :func:`record` (then spec, plan and
            cfg only name the robot).
        episode: simulate this episode rather than :func:`sim.jump` (see :func:`record`),
            e.g. a rolling jump onto a step, drawn on its ground.

    Returns:
        The path written.
    """
    import mujoco

    from wheeljump.trajectory import PHASE_NAMES

    out = check_out(out_path, VIDEO_SUFFIXES)
    check_size(width, height, even=out.suffix.lower() == ".mp4")
    if not isinstance(fps, int) or not 1 <= fps <= 240:
        raise InputError(f"fps must be an integer in [1, 240], got {fps!r}")
    if not (math.isfinite(playback) and MIN_PLAYBACK <= playback <= MAX_PLAYBACK):
        raise InputError(
            f"playback rate must be in [{MIN_PLAYBACK:g}, {MAX_PLAYBACK:g}] (1: real time), got {playback}"
        )
    rec = recording or record(spec, plan, cfg, episode)
    scene = rec.scene
    m = render_model(spec, width, height, scene)
    d = mujoco.MjData(m)
    cam = choose_camera(m, d, camera, rec.qpos, width, height, scene)
    t = rec.time
    frame_times = np.arange(t[0], t[-1] + 1e-9, playback / fps)
    idx = np.minimum(np.searchsorted(t, frame_times), len(t) - 1)
    frames = []
    with Offscreen(m, width, height) as r:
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
