"""``wheeljump stand`` and ``wheeljump jump``: one episode, its metrics printed."""

from __future__ import annotations

import math
import sys

import click

from wheeljump.cli._common import jump_plan, plan_options, positive, print_result, robot_spec
from wheeljump.errors import InputError


@click.command()
@click.option(
    "--height", type=float, default=None, help="Leg height, hip to axle (m) [default: the stance's]."
)
@click.option("--duration", type=float, default=5.0, show_default=True, help="Seconds.")
@click.option("--speed", type=float, default=0.0, show_default=True, help="Forward speed to roll at (m/s).")
@click.option(
    "--push",
    type=float,
    default=0.0,
    show_default=True,
    help="Horizontal impulse on the body at mid-time (N·s).",
)
@click.option("--robot", "robot_file", type=str, default=None)
@click.option("--json", "as_json", is_flag=True)
def stand(
    height: float | None, duration: float, speed: float, push: float, robot_file: str | None, as_json: bool
) -> None:
    """Balance, squat smoothly to a leg height and hold; with --speed, while rolling."""
    from wheeljump import metrics, motion, sim
    from wheeljump.controller import ControllerConfig

    spec = robot_spec(robot_file)
    motion.check_speed(speed)
    height = ControllerConfig().stance_length if height is None else height
    lo, hi = spec.leg.min_length, 0.99 * spec.max_length
    if not math.isfinite(height) or not (lo <= height <= hi):
        raise InputError(
            f"--height must be a leg length in [{lo:.3f}, {hi:.3f}] m for this robot, got {height}"
        )
    cfg = ControllerConfig()
    shortest = cfg.settle_time + cfg.squat_time + metrics.SETTLE_MARGIN + 0.5
    positive("--duration", duration, shortest, 600.0, "s")
    if not math.isfinite(push) or abs(push) > 20:
        raise InputError(f"--push must be an impulse in [-20, 20] N·s, got {push}")
    tr = sim.stand(spec, height, duration, push, cfg, speed)
    m = metrics.stand_metrics(tr, height, spec, speed)
    title = f"stand at {height} m" + (f", rolling at {speed} m/s" if speed else "")
    print_result(m.as_dict(), as_json, title)
    if tr.diverged:
        _diverged(tr)
    if m.fell:
        sys.exit(3)


def _diverged(tr) -> None:
    """A simulation fault ends the command with its reason and exit code 3."""
    click.echo(
        f"error: the simulation diverged at t = {tr.time[-1]:.3f} s ({tr.diverged}); "
        f"the robot spec or plan is outside what it can integrate",
        err=True,
    )
    sys.exit(3)


@click.command()
@click.option("--height", type=float, required=True, help="Desired wheel clearance (m).")
@plan_options
@click.option("--study", type=str, default=None, help="Stored study for --method botp (its best).")
@click.option("--storage", type=str, default=None, help="Storage URL of --study.")
@click.option(
    "--library",
    "library_file",
    type=str,
    default=None,
    help="Jump parameter library (any height in its range, no new search).",
)
@click.option("--robot", "robot_file", type=str, default=None)
@click.option(
    "--save-trajectory",
    type=click.Path(dir_okay=False),
    default=None,
    help="Write the time series (.csv or .npz).",
)
@click.option("--json", "as_json", is_flag=True)
def jump(
    height,
    method,
    model,
    stiffness,
    plan_file,
    study,
    storage,
    library_file,
    robot_file,
    save_trajectory,
    as_json,
):
    """Jump to a wheel clearance with a baseline or an optimized plan."""
    from wheeljump import metrics, plans, sim
    from wheeljump.files import check_writable

    if save_trajectory:
        check_writable(save_trajectory, "--save-trajectory")
    spec = robot_spec(robot_file)
    plans.check_height(spec, height)
    positive("--stiffness", stiffness, 0.0, 1e6, "N/m")
    if library_file is not None:  # a library gives a BOTP plan, whatever --method says
        method = "botp"
    plan = jump_plan(spec, height, method, model, stiffness, plan_file, study, storage, library_file)
    tr = sim.jump(spec, plan)
    m = metrics.jump_metrics(tr, height)
    out = {"method": method, "model": model if method != "botp" else None, **m.as_dict()}
    if save_trajectory:
        tr.save(save_trajectory)
    print_result(out, as_json, f"jump to {height} m ({method})")
    if tr.diverged:
        _diverged(tr)
    if not m.landed:
        click.echo(
            f"error: the jump did not land ({m.failure or 'not calm on its wheels in time'}); "
            f"try a lower --height or --method botp",
            err=True,
        )
        sys.exit(3)
