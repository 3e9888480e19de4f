"""``wheeljump render`` and ``wheeljump plot``: a jump as a video or afterimage, a trajectory
as a figure."""

from __future__ import annotations

from pathlib import Path

import click

from wheeljump.cli._common import jump_plan, plan_options, positive, robot_spec
from wheeljump.errors import InputError

RENDER_SUFFIXES = (".mp4", ".gif", ".png")


def _size(text: str | None, default: tuple[int, int]) -> tuple[int, int]:
    if text is None:
        return default
    w, sep, h = text.lower().partition("x")
    if not (sep and w.isdigit() and h.isdigit()):
        raise InputError(f"--size must be WIDTHxHEIGHT in pixels, e.g. 640x480, got {text!r}")
    return int(w), int(h)


@click.command()
@click.option("--height", type=float, required=True, help="Desired wheel clearance (m).")
@plan_options
@click.option("--robot", "robot_file", type=str, default=None)
@click.option(
    "--out",
    required=True,
    type=click.Path(dir_okay=False),
    help="Video (.mp4, .gif) or afterimage (.png) to write.",
)
@click.option("--fps", type=int, default=30, show_default=True, help="Video frames per second.")
@click.option(
    "--speed",
    type=float,
    default=1.0,
    show_default=True,
    help="Video playback rate (0.25: four times slower than real time).",
)
@click.option(
    "--size",
    type=str,
    default=None,
    help="WIDTHxHEIGHT in pixels (default: 640x480 video, 1600x800 afterimage).",
)
@click.option("--poses", type=int, default=12, show_default=True, help="Afterimage: poses shown.")
@click.option(
    "--spread",
    type=float,
    default=None,
    help="Afterimage: horizontal offset between poses (m); 0 overlays them in place "
    "(default: half the robot's length).",
)
def render(height, method, model, stiffness, plan_file, robot_file, out, fps, speed, size, poses, spread):
    """Render a jump headless: a video (.mp4, .gif) or a stroboscopic afterimage (.png)."""
    import time

    from wheeljump import render as render_mod

    suffix = Path(out).suffix.lower()
    if suffix not in RENDER_SUFFIXES:
        raise InputError(f"--out must end in {', '.join(RENDER_SUFFIXES)} (video or afterimage), got {out!r}")
    from wheeljump.files import check_writable

    check_writable(out, "--out")
    _size(size, (0, 0))
    render_mod.gl_backend()  # no OpenGL backend (or a bad MUJOCO_GL) fails here, in one line
    from wheeljump import plans  # imports mujoco, which rejects a bad MUJOCO_GL with a traceback

    spec = robot_spec(robot_file)
    plans.check_height(spec, height)
    positive("--stiffness", stiffness, 0.0, 1e6, "N/m")
    plan = jump_plan(spec, height, method, model, stiffness, plan_file)
    t0 = time.perf_counter()
    if suffix == ".png":
        w, h = _size(size, (1600, 800))
        render_mod.render_afterimage(spec, plan, None, out, width=w, height=h, n_poses=poses, spread=spread)
    else:
        w, h = _size(size, (640, 480))
        render_mod.render_video(spec, plan, None, out, fps=fps, width=w, height=h, speed=speed)
    click.echo(f"wrote {out} ({time.perf_counter() - t0:.1f} s, {render_mod.gl_backend()})")


@click.group()
def plot() -> None:
    """Figures."""


@plot.command("trajectory")
@click.argument("file", type=str)
@click.option("--out", required=True, type=click.Path(dir_okay=False), help="PNG to write.")
def plot_trajectory(file: str, out: str) -> None:
    """Wheel and body height, knee torque and angle over time, phases shaded."""
    from wheeljump.files import check_writable

    if Path(out).suffix.lower() != ".png":
        raise InputError(f"--out must be a .png file, got {out!r}")
    check_writable(out, "--out")
    p = Path(file)
    if not p.is_file():
        raise InputError(f"trajectory file not found: {p}")
    from wheeljump import report
    from wheeljump.trajectory import Trajectory

    try:
        tr = Trajectory.load(p)
    except Exception:
        raise InputError(
            f"{p} is not a wheeljump trajectory (.csv or .npz from `jump --save-trajectory`)"
        ) from None
    report.plot_trajectory(tr, out)
    click.echo(f"wrote {out}")
