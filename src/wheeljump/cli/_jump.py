"""``wheeljump stand`` and ``wheeljump jump``: one episode, its metrics printed."""

from __future__ import annotations

import math
import sys

import click

from wheeljump.cli._common import (
    check_takeoff,
    jump_plan,
    jump_scenario,
    library_method,
    plan_options,
    positive,
    print_result,
    robot_spec,
    scene_options,
    stored_plan_options,
    takeoff_options,
)
from wheeljump.errors import InputError

# s a rolling jump's run may last after its first feature: the sequencer's longest landing
# (JumpTiming.after_touchdown) and the roll after it (rolling.ROLL_AFTER_LANDING), written out
# so that parsing a command line does not import the simulation stack
ONE_RUN_ROLL = 2.0 + 1.2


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
    from wheeljump import leg_range, metrics, motion, sim
    from wheeljump.controller import ControllerConfig

    spec = robot_spec(robot_file)
    motion.check_speed(speed)
    height = leg_range.stance_length(spec) if height is None else height
    lo, longest = leg_range.stroke(spec)
    hi = min(longest, 0.99 * spec.max_length)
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
@click.option(
    "--height",
    type=float,
    default=None,
    help="Desired wheel clearance (m) [default: the middle of the robot's reachable range]; "
    "with --step or --obstacle the planner's.",
)
@plan_options
@stored_plan_options
@scene_options
@takeoff_options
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
    speed,
    steps,
    obstacles,
    margin,
    robust_takeoff,
    perturb,
    robot_file,
    save_trajectory,
    as_json,
):
    """Jump to a wheel clearance with a baseline or an optimized plan; with --speed while
    rolling, onto a --step or over an --obstacle."""
    from wheeljump import metrics, scenario
    from wheeljump.files import check_writable

    if save_trajectory:
        check_writable(save_trajectory, "--save-trajectory")
    check_takeoff(robust_takeoff, perturb)
    spec = robot_spec(robot_file)
    scene, crossing, height = rolling_target(spec, height, speed, steps, obstacles, margin)
    method = library_method(method, library_file)

    def make_plan(h: float):
        return jump_plan(spec, h, method, model, stiffness, plan_file, study, storage, library_file)

    asked = jump_scenario(
        spec, make_plan, height, speed, scene, crossing, library_file, robust_takeoff, perturb
    )
    if stiffness is not None:
        positive("--stiffness", stiffness, 0.0, 1e6, "N/m")
    flown = scenario.run(asked)
    tr, height = flown.trajectory, flown.height
    out: dict = {"method": method, "model": model if method != "botp" else None, **flown.as_dict()}
    m = metrics.jump_metrics(tr, height)
    out.update(m.as_dict())
    sm = None
    if not scene.flat:
        sm = metrics.scene_metrics(tr, spec.wheel.radius)
        out.update(scene=scene.as_dict(), margin=margin, **sm.as_dict())
    elif speed:
        sm = metrics.scene_metrics(tr, spec.wheel.radius)
        out.update(speed_before=sm.speed_before, speed_after=sm.speed_after)
    if save_trajectory:
        tr.save(save_trajectory)
    where = ", ".join(f.label() for f in scene.features)
    title = f"jump to {height:.4g} m ({method})" + (f" at {speed:g} m/s" if speed else "")
    if out.get("approach_speed", speed) != speed:
        title += f" (approach {out['approach_speed']:g} m/s)"
    print_result(out, as_json, title + (f" over {where}" if where else ""))
    if tr.diverged:
        _diverged(tr)
    if not m.landed:
        click.echo(
            f"error: the jump did not land ({m.failure or 'not calm on its wheels in time'}); "
            f"try a lower --height or --method botp",
            err=True,
        )
        sys.exit(3)
    if sm is not None and not scene.flat and (sm.hit_obstacle or sm.edge_clearance < 0):
        click.echo(
            f"error: the jump hit the scene (edge clearance {sm.edge_clearance:.3f} m, "
            f"peak side force {sm.scene_peak_force:.0f} N); try a larger --margin or --method botp",
            err=True,
        )
        sys.exit(3)


def rolling_target(spec, height, speed, steps, obstacles, margin):
    """(scene, crossing, desired clearance m) of a jump command's options, checked."""
    from wheeljump import motion, moving, reach
    from wheeljump import scene as scene_mod
    from wheeljump.controller import ControllerConfig

    motion.check_speed(speed)
    sc = scene_mod.parse(steps, obstacles)
    if sc.flat:
        if height is None:
            return sc, None, reach.default_height(spec)
        return sc, None, reach.check_height(spec, height)
    if height is not None:
        raise InputError(
            "--height is the planner's with --step or --obstacle (the top plus --margin); leave it out"
        )
    if not (math.isfinite(margin) and 0.0 <= margin <= moving.MAX_MARGIN):
        raise InputError(f"--margin must be a clearance in [0, {moving.MAX_MARGIN:g}] m, got {margin}")
    start_clearance = spec.wheel.radius + spec.body.size[0] / 2  # m from the start to an edge
    top = reach.reachable_max(spec)
    scene_mod.check(sc, start_clearance, top - margin)
    moving.check_one_jump(sc, speed, ONE_RUN_ROLL)
    crossing = moving.first_crossing(sc, speed, margin, spec.gravity, spec.wheel.radius)
    assert crossing is not None
    if crossing.clearance > top:
        raise InputError(
            f"{type(crossing.feature).__name__.lower()} {crossing.feature.label()} at {speed:g} m/s needs a "
            f"jump to {crossing.clearance:.3f} m; this robot reaches at most {top:.3f} m: roll faster "
            f"or give a lower one"
        )
    reach.check_height(spec, crossing.clearance)
    cfg = ControllerConfig()  # the run-up a push just short of the edge needs (no simulation)
    ramp = motion.speed_change(spec, 0.0, speed, cfg.settle_time)
    moving.check_run_up(
        moving.RunUp(ramp, crossing.feature.start - spec.wheel.radius),
        cfg.settle_time,
        cfg.squat_time,
        cfg.hold_time,
    )
    return sc, crossing, crossing.clearance
