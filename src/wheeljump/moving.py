"""The moving jump: where to take off, and how high, to get over a step or an obstacle. Pure.

The robot rolls up to the speed ``V`` (m/s, :func:`motion.speed_change`), squats while
rolling, pushes when its axle reaches the take-off point and flies at ``V``. The planner
puts the wheels' apex where the wheels must be highest (:func:`crossing`):

- a :class:`~wheeljump.scene.Step` ``S`` high at ``D``: over the edge (``x = D``), at
  ``S + margin``, so that the wheels pass the edge ``margin`` above the top and land on
  it just beyond, after a drop of ``margin``;
- an :class:`~wheeljump.scene.Obstacle` ``S`` high from ``D`` to ``D + W``: over its
  middle, high enough that the ballistic arc is ``margin`` above the top at both of its
  edges: ``S + margin + g (W / 2V)^2 / 2``.

The take-off point follows from the jump's own run: :class:`JumpRun` is the distance
(m) from the push start to the wheels' apex and the push's timing, measured on a
nominal rolling jump on flat ground (:func:`wheeljump.sim.rolling_jump` runs it);
the push starts at ``apex_x - apex_distance``. :func:`check_run_up` refuses a scene
whose first edge is too close for the run-up (speeding up, squatting, pushing) or a
speed the jump cannot use.
"""

from __future__ import annotations

from dataclasses import dataclass

from wheeljump.errors import InputError
from wheeljump.motion import SpeedTrajectory
from wheeljump.scene import Feature, Obstacle, Scene

DEFAULT_MARGIN = 0.03  # m, the wheels' clearance over an edge the planner aims at
LEAST_SPEED = 0.2  # m/s, the least run-up speed that carries the robot over an edge
START_MARGIN = 0.05  # m of roll at constant speed before the push, beyond the least


@dataclass(frozen=True)
class Crossing:
    """Where the planner wants the wheels' apex, and how high (m)."""

    feature: Feature
    apex_x: float  # m, axle x at the wheels' apex
    clearance: float  # m, the wheels' apex above the floor (the jump's desired height)
    margin: float  # m

    @property
    def top(self) -> float:
        """m, the height of the surface the wheels pass over."""
        return self.feature.height


def crossing(feature: Feature, speed: float, margin: float, gravity: float) -> Crossing:
    """The apex that takes the wheels ``margin`` (m) over ``feature`` at ``speed`` (m/s)."""
    if speed < LEAST_SPEED:
        raise InputError(
            f"--speed {speed:g} m/s cannot carry the robot onto or over "
            f"{type(feature).__name__.lower()} {feature.label()}: give at least {LEAST_SPEED:g} m/s"
        )
    if isinstance(feature, Obstacle):
        half_time = feature.depth / 2 / speed  # s over half the obstacle
        drop = 0.5 * gravity * half_time**2
        return Crossing(feature, feature.distance + feature.depth / 2, feature.height + margin + drop, margin)
    return Crossing(feature, feature.distance, feature.height + margin, margin)


@dataclass(frozen=True)
class JumpRun:
    """A rolling jump's own timing, measured on flat ground at the planned speed."""

    apex_distance: float  # m, axle travel from the push start to the wheels' apex
    push_time: float  # s, push start -> lift-off
    apex_time: float  # s, push start -> the wheels' apex


@dataclass(frozen=True)
class RunUp:
    """How a rolling jump starts: speed up along ``speed`` and push when the axle's
    odometry reaches ``push_at`` (m; None: as soon as squatted at speed)."""

    speed: SpeedTrajectory
    push_at: float | None = None


def push_point(c: Crossing, run: JumpRun) -> float:
    """Axle x (m) where the push starts so that the apex falls at ``c.apex_x``."""
    return c.apex_x - run.apex_distance


def check_run_up(run_up: RunUp, settle_time: float, squat_time: float, hold_time: float) -> RunUp:
    """``run_up`` if the robot can reach the speed, squat and hold before it must push
    (the squat may overlap the speed change; the hold may not)."""
    ramp, push_at = run_up.speed, run_up.push_at
    if push_at is None:
        return run_up
    earliest = max(settle_time + squat_time + hold_time, ramp.t_end + hold_time)  # s
    ready = ramp.distance(earliest) + START_MARGIN  # m
    if push_at < ready:
        raise InputError(
            f"the edge is too close for a run-up at {ramp.end:g} m/s: the push would start "
            f"{push_at:.2f} m ahead, the robot needs {ready:.2f} m to reach the speed and squat; "
            f"move the step or obstacle {ready - push_at + 0.01:.2f} m farther or roll slower"
        )
    return run_up


def first_crossing(scene: Scene, speed: float, margin: float, gravity: float) -> Crossing | None:
    """The crossing of the scene's nearest feature (None on flat ground)."""
    f = scene.next_feature(0.0)
    return None if f is None else crossing(f, speed, margin, gravity)
