"""``wheeljump render`` and ``wheeljump plot``: a jump as a video or afterimage, a trajectory
as a figure."""

from __future__ import annotations

from pathlib import Path

import click

from wheeljump.cli._common import (
    check_takeoff,
    jump_plan,
    jump_scenario,
    library_method,
    plan_options,
    positive,
    robot_spec,
    scene_options,
    stored_plan_options,
    takeoff_options,
)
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
@click.option(
    "--height",
    type=float,
    default=None,
    help="Desired wheel clearance (m); with --step or --obstacle the planner's.",
)
@plan_options
@stored_plan_options
@scene_options
@takeoff_options
@click.option("--robot", "robot_file", type=str, default=None)
@click.option(
    "--out",
    required=True,
    type=click.Path(dir_okay=False),
    help="Video (.mp4, .gif) or afterimage (.png) to write.",
)
@click.option("--fps", type=int, default=30, show_default=True, help="Video frames per second.")
@click.option(
    "--playback",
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
    "(default: half the robot's length; 0 for a rolling jump, its poses along its path).",
)
def render(
    height,
    method,
    model,
    stiffness,
    plan_file,
    study,
    storage,
    library_file,
    speed,
    steps,
    obstacles,
    margin,
    robust_takeoff,
    perturb,
    robot_file,
    out,
    fps,
    playback,
    size,
    poses,
    spread,
):
    """Render a jump headless: a video (.mp4, .gif) or a stroboscopic afterimage (.png);
    with --speed while rolling, onto a --step or over an --obstacle: the episode `jump`
    runs for the same options."""
    import functools
    import time

    from wheeljump import render as render_mod
    from wheeljump.cli._jump import rolling_target

    suffix = Path(out).suffix.lower()
    if suffix not in RENDER_SUFFIXES:
        raise InputError(f"--out must end in {', '.join(RENDER_SUFFIXES)} (video or afterimage), got {out!r}")
    from wheeljump.files import check_writable

    check_writable(out, "--out")
    _size(size, (0, 0))
    render_mod.gl_backend()  # no OpenGL backend (or a bad MUJOCO_GL) fails here, in one line
    from wheeljump import (
        plans,  # noqa: F401  (imports mujoco, which rejects a bad MUJOCO_GL with a traceback)
        scenario,
    )

    check_takeoff(robust_takeoff, perturb)
    spec = robot_spec(robot_file)
    scene, crossing, height = rolling_target(spec, height, speed, steps, obstacles, margin)
    method = library_method(method, library_file)

    @functools.cache
    def make_plan(h: float):
        return jump_plan(spec, h, method, model, stiffness, plan_file, study, storage, library_file)

    asked = jump_scenario(
        spec, make_plan, height, speed, scene, crossing, library_file, robust_takeoff, perturb
    )
    if stiffness is not None:
        positive("--stiffness", stiffness, 0.0, 1e6, "N/m")

    def episode(on_step):
        return scenario.run(asked, on_step).trajectory

    plan = make_plan(height)
    t0 = time.perf_counter()
    if suffix == ".png":
        w, h = _size(size, (1600, 800))
        render_mod.render_afterimage(
            spec, plan, None, out, width=w, height=h, n_poses=poses, spread=spread, episode=episode
        )
    else:
        w, h = _size(size, (640, 480))
        render_mod.render_video(
            spec, plan, None, out, fps=fps, width=w, height=h, playback=playback, episode=episode
        )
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
