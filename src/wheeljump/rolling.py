"""Rolling jumps: a run-up to a speed, a push at a take-off point, the roll after landing.

The take-off point of a jump onto a step or over an obstacle comes from the plan's own
rolling jump on flat ground (:func:`flat_run`, its :func:`jump_run`: the push-to-apex
distance and the wheels' path, :mod:`moving`); :func:`rolling_jump` flies the jump in the
scene from it. The episodes are :mod:`sim`'s; choosing the take-off point and the apex over
a feature is :mod:`crossing`'s.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from wheeljump import motion, moving
from wheeljump.controller import JumpPlan
from wheeljump.errors import InputError
from wheeljump.mujoco_plant import OnStep
from wheeljump.plant import Disturbance
from wheeljump.robot import RobotSpec
from wheeljump.scene import FLAT, Scene
from wheeljump.sequencer import JumpSequencer, JumpTiming
from wheeljump.sim import episode, jump
from wheeljump.trajectory import FLIGHT, Trajectory

ROLL_AFTER_LANDING = 1.2  # s a rolling jump's episode goes on after `landed` (its speed after)
CALIBRATION_ROLL = 0.2  # s the flat-ground run rolls at constant speed before its push
ROLLING_TIMING = JumpTiming(settle_after_landed=ROLL_AFTER_LANDING)  # a rolling jump's episode


def jump_run(tr: Trajectory, seq: JumpSequencer | None = None) -> moving.JumpRun:
    """The push-to-apex distance, times and wheel path of a rolling jump's trajectory
    (:mod:`moving`); with its sequencer ``seq``, the odometry's scale and zero (the axle's
    true travel per metre of odometry between the speed's end and the push: a compliant
    tyre rolls on a radius a little short of its own, and creeps while it speeds up).

    Raises:
        InputError: the jump did not leave the ground.
    """
    flying = np.flatnonzero(tr.phase == FLIGHT)
    if "push_start" not in tr.events or "liftoff" not in tr.events or not len(flying):
        raise InputError(
            "the rolling jump did not leave the ground on flat ground; "
            "try a higher --height or a slower --speed"
        )
    i_push = int(np.searchsorted(tr.time, tr.events["push_start"]))
    i_apex = int(flying[np.argmax(np.min(tr.wheel_bottom[flying], axis=1))])
    i_end = int(flying[-1]) + 1
    axle = tr.axle_x.mean(axis=1)
    t0 = tr.events["push_start"]
    return moving.JumpRun(
        apex_distance=float(axle[i_apex] - axle[i_push]),
        push_time=tr.events["liftoff"] - t0,
        apex_time=float(tr.time[i_apex] - t0),
        travel=axle[i_push:i_end] - axle[i_push],
        bottom=np.min(tr.wheel_bottom[i_push:i_end], axis=1),
        **_odometry(tr, axle, i_push, seq),
        predicted_apex=tr.predicted_apex,
    )


def _odometry(tr: Trajectory, axle: np.ndarray, i_push: int, seq: JumpSequencer | None) -> dict[str, Any]:
    if seq is None or seq.run_up is None or seq.push_travel is None or seq.ramp_end_travel is None:
        return {}
    i_end = int(np.searchsorted(tr.time, seq.run_up.speed.t_end))
    rolled = seq.push_travel - seq.ramp_end_travel
    scale = float((axle[i_push] - axle[i_end]) / rolled) if rolled > 1e-3 else 1.0
    return {
        "odometry_scale": scale,
        "ramp_end_x": float(axle[i_end]),
        "ramp_end_travel": seq.ramp_end_travel,
        "push_speed": seq.push_speed,
    }


def run_up_speed(spec: RobotSpec, plan: JumpPlan, speed: float) -> motion.SpeedTrajectory:
    """The speed change of a rolling jump's run-up to ``speed`` (m/s), from the plan's
    ``settle_time``."""
    return motion.speed_change(spec, 0.0, speed, plan.config.settle_time)


def flat_run(spec: RobotSpec, plan: JumpPlan, speed: float) -> tuple[Trajectory, moving.JumpRun]:
    """The plan's rolling jump on flat ground at ``speed`` (m/s; the episode goes on
    :data:`ROLL_AFTER_LANDING` s after ``landed``), and its :func:`jump_run`."""
    return _on_flat_ground(
        spec, plan, moving.RunUp(run_up_speed(spec, plan, speed), roll_after=CALIBRATION_ROLL)
    )


def _on_flat_ground(
    spec: RobotSpec,
    plan: JumpPlan,
    run_up: moving.RunUp,
    plant: RobotSpec | None = None,
    disturbance: Disturbance = Disturbance(),
) -> tuple[Trajectory, moving.JumpRun]:
    """The plan's rolling jump along ``run_up`` on flat ground (flown by ``plant``) and its
    :func:`jump_run` (InputError if it did not lift off)."""
    seq = JumpSequencer(plan, plan.config, ROLLING_TIMING, run_up)
    tr = episode(spec, seq, plant=plant, disturbance=disturbance)
    return tr, jump_run(tr, seq)


def pushed_at(
    plan: JumpPlan, ramp: motion.SpeedTrajectory, run: moving.JumpRun, push_x: float
) -> moving.RunUp:
    """The run-up along ``ramp`` that pushes when the axle reaches ``push_x`` (m) on the path
    ``run`` was measured on (its odometry, the lead its push speed and apex time give).

    Raises:
        InputError: the point is too close for the run-up (:func:`moving.check_run_up`).
    """
    cfg = plan.config
    return moving.check_run_up(
        moving.RunUp(ramp, run.odometry_at(push_x), speed_lead=run.apex_time, lead_speed=run.push_speed),
        cfg.settle_time,
        cfg.squat_time,
        cfg.hold_time,
    )


def flat_run_at(
    spec: RobotSpec,
    plan: JumpPlan,
    speed: float,
    run: moving.JumpRun,
    push_x: float,
    plant: RobotSpec | None = None,
    disturbance: Disturbance = Disturbance(),
) -> tuple[moving.JumpRun, float]:
    """The :func:`jump_run` of the plan's rolling jump on flat ground at ``speed`` (m/s) with
    the run-up a jump pushed at ``push_x`` (m, planned on ``run``) flies
    (:func:`pushed_at`): up to the feature, the same episode as that jump's; flown by
    ``plant`` (``spec`` by default) with ``disturbance``. Returns (that run, the axle's x m
    at its push start)."""
    run_up = pushed_at(plan, run_up_speed(spec, plan, speed), run, push_x)
    tr, flown = _on_flat_ground(spec, plan, run_up, plant, disturbance)
    i_push = int(np.searchsorted(tr.time, tr.events["push_start"]))
    return flown, float(tr.axle_x[i_push].mean())


def robot_paths(
    spec: RobotSpec,
    plan: JumpPlan,
    speed: float,
    run: moving.JumpRun,
    push_x: float,
    robots: Sequence[tuple[RobotSpec, Disturbance]],
) -> list[tuple[moving.JumpRun, float]]:
    """The flat-ground paths of ``robots`` (plants and disturbances) flying the jump that
    pushes at ``push_x`` (m, planned on the nominal ``run``), each with the offset (m) of its
    push start from that point (their drives and odometry trigger it elsewhere); a robot
    whose jump does not leave the ground is left out."""
    paths = []
    for plant, disturbance in robots:
        try:
            r, x = flat_run_at(spec, plan, speed, run, push_x, plant, disturbance)
        except InputError:
            continue
        paths.append((r, x - push_x))
    return paths


def rolling_jump(
    spec: RobotSpec,
    plan: JumpPlan,
    speed: float,
    scene: Scene = FLAT,
    crossing: moving.Crossing | None = None,
    timing: JumpTiming = JumpTiming(),
    plant: RobotSpec | None = None,
    disturbance: Disturbance = Disturbance(),
    on_step: OnStep | None = None,
    run: moving.JumpRun | None = None,
    roll_on: float | None = None,
) -> tuple[Trajectory, moving.JumpRun, moving.RunUp]:
    """A jump while rolling at ``speed`` (m/s), over ``crossing``'s feature of ``scene``;
    with ``roll_on`` (m/s), back to that speed from the touchdown (after a faster approach).

    The take-off point comes from the plan's own rolling jump on flat ground (the nominal
    robot ``spec``; ``run``, if given, e.g. a library's, instead of simulating it): its
    push-to-apex distance puts the apex at ``crossing.apex_x`` (:func:`moving.push_point`)
    unless the crossing names its take-off point. Without a crossing (and no ``run``),
    that flat-ground jump is the result. The episode goes on :data:`ROLL_AFTER_LANDING` s
    after ``landed``.

    Returns:
        (the trajectory, the flat-ground run it was planned on, the run-up used).

    Raises:
        InputError: the flat-ground jump did not lift off, or the edge is too close.
    """
    if crossing is not None and crossing.descent_delay:
        plan = replace(plan, descent_delay=crossing.descent_delay)
    timing = replace(timing, settle_after_landed=max(timing.settle_after_landed, ROLL_AFTER_LANDING))
    ramp = run_up_speed(spec, plan, speed)
    if run is None:
        flat, run_ = flat_run(spec, plan, speed)
        if crossing is None and plant is None and disturbance == Disturbance() and on_step is None:
            return flat, run_, moving.RunUp(ramp)
    else:
        run_ = run
    if crossing is None:
        run_up = moving.RunUp(ramp)
    else:
        run_up = pushed_at(plan, ramp, run_, moving.push_point(crossing, run_))
    if roll_on is not None and roll_on != speed:
        run_up = replace(run_up, roll_on=motion.speed_change(spec, speed, roll_on, 0.0))
    tr = jump(
        spec,
        plan,
        timing=timing,
        on_step=on_step,
        plant=plant,
        disturbance=disturbance,
        scene=scene,
        run_up=run_up,
    )
    return tr, run_, run_up
