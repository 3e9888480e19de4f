"""Planning a rolling jump over a feature: its take-off point, its apex, its approach speed.

A jump onto a step or over an obstacle is planned on the nominal robot's rolling jumps on
flat ground (:mod:`wheeljump.rolling`): :func:`choose_over` picks the take-off
point on the plan's own wheel path and raises the apex until the wheels clear the feature's
edge by the crossing's margin (for perturbed robots too, with ``robots``); :func:`plan_over`
flies it in the scene and rolls faster to the push when the robot would not get there;
:func:`fly_over` flies a planned jump again (another plant, a disturbance, a renderer);
:func:`jump_over` does both. Planning sits above the episodes: this module calls them, they
never call it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

from wheeljump import metrics, motion, moving
from wheeljump.controller import JumpPlan
from wheeljump.errors import InputError
from wheeljump.mujoco_plant import OnStep
from wheeljump.plant import Disturbance
from wheeljump.robot import RobotSpec
from wheeljump.rolling import flat_run, flat_run_at, robot_paths, rolling_jump
from wheeljump.scene import Feature, Scene, Step
from wheeljump.trajectory import Trajectory

MAX_RAISES = 6  # times jump_over may raise the apex of a jump over an obstacle
RAISE_EXTRA = 0.005  # m added to each raise beyond the clearance missing
MAX_RAISE = 0.05  # m, the largest single raise
# s: the take-off may come this much late or early and still clear (and land beyond): 1 cm at
# 1 m/s. A time, not a distance: what moves the take-off point is when the push acts (the
# control step, the drives' delay, the odometry's trigger), so a slow run-up misses by less.
# The nominal robot misses its planned point by at most 4.3 mm at 0.6-1.5 m/s.
PUSH_SLACK_TIME = 0.01
RAISE_TOLERANCE = 0.005  # m of the margin a path may miss before the apex is raised
CALIBRATION_PASSES = 3  # flat-ground runs at most on the jump's own run-up (choose_over)


def choose_over(
    spec: RobotSpec,
    make_plan: Callable[[float], JumpPlan],
    speed: float,
    crossing: moving.Crossing,
    top: float,
    make_run: Callable[[float, JumpPlan], moving.JumpRun] | None = None,
    robots: Sequence[tuple[RobotSpec, Disturbance]] = (),
) -> tuple[JumpPlan, moving.JumpRun, moving.Crossing]:
    """The plan ``make_plan(height m)``, its flat-ground run and the crossing (its take-off
    point and clearance) of a jump at ``speed`` (m/s) over ``crossing``'s feature; with
    ``robots`` (plants and disturbances: what the robot may be), planned for them too.

    - The take-off point is chosen on the plan's own flat-ground path
      (:func:`moving.best_push_point`: the point that keeps the wheels farthest from the
      feature and lands them beyond it even when the take-off is ``PUSH_SLACK_TIME`` late
      or early).
    - The path is then measured again on the jump's own run-up (:func:`flat_run_at`: the
      calibration's short roll pushes at another speed) and the point chosen again, until
      it moves less than ``moving.PUSH_STEP`` (``CALIBRATION_PASSES`` runs at most). A
      library's paths (``make_run(height m, plan)``, its
      :class:`~wheeljump.moving.RunGrid`) are used as they are, with no simulation.
    - When the wheels' height over the feature there (:func:`moving.path_gap`, the metrics'
      edge clearance) falls short of the margin by more than ``RAISE_TOLERANCE`` (a slow
      run-up: the wheels rise while they pass the edge), the apex is raised by what is
      missing (at most ``MAX_RAISE``, never beyond ``top`` m) and the path measured again;
      a raise that passes the margin by more than ``RAISE_TOLERANCE`` is halved back toward
      the last miss (``MAX_RAISES`` paths at most). The lowest passing apex is flown.
    - A plan whose flight trims its tuck (BOTP's) and carries no nominal apex gets the
      run's predicted one (``JumpPlan.flight_apex``): on another robot (its drives, its
      masses) the tuck is trimmed so the wheels' apex stays where the nominal rolling jump
      puts it.
    - With ``robots``, each of them then flies that jump on flat ground
      (:func:`robot_paths`) and the point is chosen again on all their paths and the
      nominal one (:func:`moving.best_push_point_of`: the least clearance over them), the
      margin asked of the lowest of them: the robust take-off.

    Raises:
        InputError: no take-off point carries the wheels over the feature.
    """
    feature = crossing.feature
    needed = crossing.margin - RAISE_TOLERANCE  # m over the feature
    enough = crossing.margin + RAISE_TOLERANCE  # m: a raise that passes it by more is halved
    height, failed_at, passed = crossing.clearance, None, None
    slack = PUSH_SLACK_TIME * speed  # m of the take-off point
    for _ in range(MAX_RAISES + 1):
        plan = replace(make_plan(height), descent_delay=crossing.descent_delay)
        run_ = make_run(height, plan) if make_run is not None else flat_run(spec, plan, speed)[1]
        guess = crossing.apex_x - run_.apex_distance
        push_at, _, distance = moving.best_push_point(run_, feature, spec.wheel.radius, guess, slack)
        for _ in range(CALIBRATION_PASSES if make_run is None and math.isfinite(distance) else 0):
            run_ = flat_run_at(spec, plan, speed, run_, push_at)[0]  # the jump's own run-up
            moved = push_at
            push_at, _, distance = moving.best_push_point(run_, feature, spec.wheel.radius, push_at, slack)
            if abs(push_at - moved) < moving.PUSH_STEP or not math.isfinite(distance):
                break
        paths = [(run_, 0.0)]
        if robots and math.isfinite(distance):
            paths += robot_paths(spec, trimmed(plan, run_), speed, run_, push_at, robots)
            r = spec.wheel.radius
            push_at, _, distance = moving.best_push_point_of(paths, feature, r, push_at, slack)
        gaps = [moving.path_gap(path, push_at + off, feature, spec.wheel.radius) for path, off in paths]
        clear = min(gaps) if distance > 0 else distance
        if clear >= needed:
            passed = (height, plan, run_, push_at, clear)
            if clear <= enough or failed_at is None:
                break
            height = 0.5 * (failed_at + height)  # between the last miss and this pass
            continue
        failed_at = height
        if height >= top:
            break
        if passed is not None:  # between this miss and the pass
            height = 0.5 * (height + passed[0])
            continue
        missing = needed - clear if math.isfinite(clear) else crossing.margin
        height = min(top, height + min(missing + RAISE_EXTRA, MAX_RAISE))
    if passed is not None:
        height, plan, run_, push_at, clear = passed
    if clear < 0.0:
        raise InputError(
            f"at {speed:g} m/s no take-off point carries the wheels over {type(feature).__name__.lower()} "
            f"{feature.label()} (their flight, raised to {height:.3f} m, still meets it); roll faster "
            f"or give a lower one"
        )
    return trimmed(plan, run_), run_, replace(crossing, clearance=height, push_at=push_at)


def trimmed(plan: JumpPlan, run: moving.JumpRun) -> JumpPlan:
    """``plan`` with ``run``'s predicted apex as its flight's trim target when it trims its
    tuck (BOTP's) and has none: on another robot (its drives, its masses) the tuck is
    trimmed so that the wheels' apex stays where the nominal rolling jump puts it."""
    if plan.flight.slew_limited and plan.flight_apex is None and run.predicted_apex is not None:
        return replace(plan, flight_apex=run.predicted_apex)
    return plan


APPROACH_STEP = 0.1  # m/s the approach speeds up by when a jump at the roll's speed fails
APPROACH_RAISES = 5  # faster approaches tried at most (up to 0.5 m/s above the roll's speed)


@dataclass(frozen=True)
class Overpass:
    """A jump over a feature planned and flown on the nominal robot (:func:`plan_over`)."""

    plan: JumpPlan
    run: moving.JumpRun  # its flat-ground run (the take-off point's path)
    crossing: moving.Crossing  # the apex flown, the take-off point, the approach speed
    trajectory: Trajectory  # the nominal robot's jump in the scene
    run_up: moving.RunUp
    speed: float  # m/s, the roll's speed (before a faster approach, and after the landing)

    @property
    def approach_speed(self) -> float:
        """m/s the run-up rolls at to the push."""
        return self.crossing.approach_speed or self.speed


def gets_over(tr: Trajectory, feature: Feature, wheel_radius: float) -> bool:
    """The jump landed on top of ``feature`` (a step) or on the ground beyond it (an
    obstacle), its wheels never below its top nor against its side."""
    m = metrics.scene_metrics(tr, wheel_radius)
    onto = "step" if isinstance(feature, Step) else "ground"
    return metrics.has_landed(tr) and not m.hit_obstacle and m.edge_clearance >= 0.0 and m.landed_on == onto


def plan_over(
    spec: RobotSpec,
    make_plan: Callable[[float], JumpPlan],
    speed: float,
    scene: Scene,
    crossing: moving.Crossing,
    top: float,
    make_run: Callable[[float, JumpPlan], moving.JumpRun] | None = None,
    robots: Sequence[tuple[RobotSpec, Disturbance]] = (),
) -> Overpass:
    """The jump over ``crossing``'s feature (:func:`choose_over`, for ``robots`` too), flown
    by the nominal robot in ``scene`` to check that it gets there (:func:`gets_over`).

    When it does not, or no take-off point carries the wheels over at ``speed`` (m/s), the
    run-up rolls faster to the push (``APPROACH_STEP`` more, ``APPROACH_RAISES`` times at
    most, never beyond ``motion.HIGHEST_SPEED``) and the robot rolls on at ``speed`` after
    landing (``RunUp.roll_on``): a robot whose flight at the roll's speed is too short to
    pass the edge and come down beyond it (Upkie at 0.5 m/s onto 0.10 m) jumps from a faster
    approach. The first approach that gets over is returned, else the jump at ``speed``.

    Raises:
        InputError: no approach has a take-off point (the one at ``speed``'s reason).
    """
    first: Overpass | None = None
    error: InputError | None = None
    for k in range(APPROACH_RAISES + 1):
        approach = round(speed + k * APPROACH_STEP, 9)
        if approach > motion.HIGHEST_SPEED:
            break  # no faster roll is commanded
        c = crossing
        if k:
            c = moving.crossing(crossing.feature, approach, crossing.margin, spec.gravity, spec.wheel.radius)
            c = replace(c, approach_speed=approach)
        try:
            plan, run_, flown = choose_over(spec, make_plan, approach, c, top, make_run, robots)
            tr, run_, run_up = rolling_jump(spec, plan, approach, scene, flown, run=run_, roll_on=speed)
        except InputError as e:
            error = error or e
            continue
        o = Overpass(plan, run_, flown, tr, run_up, speed)
        if gets_over(tr, crossing.feature, spec.wheel.radius):
            return o
        first = first or o
    if first is not None:
        return first
    assert error is not None
    raise error


def fly_over(
    spec: RobotSpec,
    o: Overpass,
    scene: Scene,
    plant: RobotSpec | None = None,
    disturbance: Disturbance = Disturbance(),
    on_step: OnStep | None = None,
) -> tuple[Trajectory, moving.RunUp]:
    """The planned jump ``o`` flown again, by ``plant`` (the robot ``spec`` plans for, by
    default) with ``disturbance``, calling ``on_step`` (a renderer's)."""
    tr, _, run_up = rolling_jump(
        spec,
        o.plan,
        o.approach_speed,
        scene,
        o.crossing,
        plant=plant,
        disturbance=disturbance,
        on_step=on_step,
        run=o.run,
        roll_on=o.speed,
    )
    return tr, run_up


def jump_over(
    spec: RobotSpec,
    make_plan: Callable[[float], JumpPlan],
    speed: float,
    scene: Scene,
    crossing: moving.Crossing,
    top: float,
    plant: RobotSpec | None = None,
    disturbance: Disturbance = Disturbance(),
    on_step: OnStep | None = None,
    make_run: Callable[[float, JumpPlan], moving.JumpRun] | None = None,
    robots: Sequence[tuple[RobotSpec, Disturbance]] = (),
) -> tuple[Trajectory, moving.JumpRun, moving.RunUp, moving.Crossing]:
    """:func:`plan_over` (for ``robots`` too), then :func:`fly_over` when a ``plant``, a
    ``disturbance`` or an ``on_step`` is given (else the nominal jump is the result).

    Returns:
        (trajectory, flat-ground run, run-up, the crossing flown).
    """
    o = plan_over(spec, make_plan, speed, scene, crossing, top, make_run, robots)
    if plant is None and disturbance == Disturbance() and on_step is None:
        return o.trajectory, o.run, o.run_up, o.crossing
    tr, run_up = fly_over(spec, o, scene, plant, disturbance, on_step)
    return tr, o.run, run_up, o.crossing
