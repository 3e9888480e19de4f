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

The take-off point follows from the jump's own run (:class:`JumpRun`): the wheels' path
from the push start to the touchdown, measured on a nominal rolling jump on flat ground
(:func:`wheeljump.rolling.flat_run`) or interpolated from a library's (:class:`RunGrid`).
:func:`best_push_point` slides that path along the ground to the point that keeps the
wheels' discs farthest from the feature even a little late and lands them beyond it even
a little early; :func:`path_gap` is then their height over it there (the metrics' edge
clearance), which :func:`wheeljump.crossing.jump_over` raises the apex for when it falls short
of the margin. The robot pushes when its wheels' odometry reaches the point
(:meth:`JumpRun.odometry_at`), moved back when it rolls faster than its run did
(:class:`RunUp`). :func:`check_run_up` refuses an edge too close for the run-up,
:func:`check_one_jump` a second feature the robot would roll into.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from wheeljump.errors import InputError
from wheeljump.motion import SpeedTrajectory
from wheeljump.scene import Feature, Obstacle, Scene, Step, wheel_gaps

DEFAULT_MARGIN = 0.03  # m, the wheels' clearance over an edge the planner aims at
MAX_MARGIN = 0.2  # m, the largest margin a command accepts
LEAST_SPEED = 0.2  # m/s, the least run-up speed that carries the robot over an edge
START_MARGIN = 0.05  # m of roll at constant speed before the push, beyond the least


@dataclass(frozen=True)
class Crossing:
    """Where the planner wants the wheels' apex, and how high (m)."""

    feature: Feature
    apex_x: float  # m, axle x at the wheels' apex
    clearance: float  # m, the wheels' apex above the floor (the jump's desired height)
    margin: float  # m
    descent_delay: float = 0.0  # s the legs stay tucked after the apex (JumpPlan.descent_delay)
    push_at: float | None = None  # m, the take-off point, when chosen on the jump's path
    approach_speed: float | None = None  # m/s the run-up rolls at to the push, when faster
    # than the roll's (crossing.plan_over); None: the roll's own


def crossing(feature: Feature, speed: float, margin: float, gravity: float, wheel_radius: float) -> Crossing:
    """The apex that takes the wheels ``margin`` (m) over ``feature`` at ``speed`` (m/s).

    Over an obstacle the legs stay tucked after the apex while the wheels' rims may still be
    over it (``(W + r) / V``), so the landing's leg extension cannot reach it; the
    take-off point and, when needed, a higher apex come from the jump's own path
    (:func:`best_push_point`).
    """
    if speed < LEAST_SPEED:
        raise InputError(
            f"--speed {speed:g} m/s cannot carry the robot onto or over "
            f"{type(feature).__name__.lower()} {feature.label()}: give at least {LEAST_SPEED:g} m/s"
        )
    if isinstance(feature, Obstacle):
        half_time = feature.depth / 2 / speed  # s over half the obstacle
        drop = 0.5 * gravity * half_time**2
        delay = (feature.depth + wheel_radius) / speed
        return Crossing(
            feature, feature.distance + feature.depth / 2, feature.height + margin + drop, margin, delay
        )
    return Crossing(feature, feature.distance, feature.height + margin, margin)


@dataclass(frozen=True)
class JumpRun:
    """A rolling jump's own timing and wheel path, measured on flat ground at the planned
    speed, from the push start to the touchdown."""

    apex_distance: float  # m, axle travel from the push start to the wheels' apex
    push_time: float  # s, push start -> lift-off
    apex_time: float  # s, push start -> the wheels' apex
    travel: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)  # m, axle x since push
    bottom: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)  # m, lower wheel's lowest
    odometry_scale: float = 1.0  # m of the axle's true travel per m of its wheels' odometry
    ramp_end_x: float = 0.0  # m, the axle's x when the speed change ended (at constant speed after)
    ramp_end_travel: float = 0.0  # m, the wheels' odometry then
    push_speed: float | None = None  # m/s, the wheels' odometry speed at the push start
    predicted_apex: float | None = None  # m, the wheels' apex the flight law predicted (its trim's
    # target on another robot: JumpPlan.flight_apex); None: not predicted (a plan without trim)

    def odometry_at(self, x: float) -> float:
        """The wheels' odometry (m from the start) when the axle reaches ``x`` (m) at constant
        speed (the run-up to it is the same as this run's: deterministic)."""
        return self.ramp_end_travel + (x - self.ramp_end_x) / self.odometry_scale

    def x_at(self, travel: float) -> float:
        """The axle's x (m) at the wheels' odometry ``travel`` (m), at constant speed."""
        return self.ramp_end_x + (travel - self.ramp_end_travel) * self.odometry_scale


def path_clearance(run: JumpRun, push_at: float, feature: Feature, wheel_radius: float) -> float:
    """The least distance (m) between the wheels' discs and ``feature`` along ``run``'s path
    pushed at ``push_at`` (m; negative: the discs cut into it); over a step, up to the
    sample that passes its edge (then the wheels are over its top, landing on it). -inf
    when the path never gets there."""
    ax = push_at + run.travel
    az = run.bottom + wheel_radius
    if isinstance(feature, Step):
        past = np.flatnonzero(ax >= feature.start)
        if not len(past):
            return -math.inf
        ax, az = ax[: past[0] + 1], az[: past[0] + 1]
    dx = np.maximum.reduce([feature.start - ax, np.zeros_like(ax), ax - feature.end])
    dz = np.maximum(az - feature.height, 0.0)
    outside = np.hypot(dx, dz)
    inside = -np.minimum(np.minimum(ax - feature.start, feature.end - ax), feature.height - az)
    dist = np.where((dx > 0) | (dz > 0), outside, inside) - wheel_radius
    return float(np.min(dist)) if len(dist) else -math.inf


def path_gap(run: JumpRun, push_at: float, feature: Feature, wheel_radius: float) -> float:
    """The least height (m) of the wheels above ``feature``'s top where they are over it, along
    ``run``'s path pushed at ``push_at`` (m; :func:`scene.wheel_gaps`, as the metrics'
    ``edge_clearance``; negative: they cut into it). -inf when they never get over it."""
    gaps = wheel_gaps(feature, push_at + run.travel, run.bottom, wheel_radius)
    return float(np.nanmin(gaps)) if np.any(np.isfinite(gaps)) else -math.inf


def least_push_point(run: JumpRun, feature: Feature, wheel_radius: float) -> float:
    """The earliest take-off point (m) whose wheels come down beyond ``feature``: an
    obstacle's far edge passed by the rims; on a step's top with the wheels' contact
    ``LAND_ON_TOP`` of a radius past its edge (+inf when the path never rises to its top)."""
    if isinstance(feature, Obstacle):
        return feature.end + wheel_radius - float(run.travel[-1])
    i_apex = int(np.argmax(run.bottom))
    down = np.flatnonzero(run.bottom[i_apex:] <= feature.height)
    if run.bottom[i_apex] <= feature.height or not len(down):
        return math.inf
    return feature.start + LAND_ON_TOP * wheel_radius - float(run.travel[i_apex + down[0]])


PUSH_SEARCH = 0.5  # m either side of the first guess the take-off point is searched in
PUSH_STEP = 0.002  # m between the take-off points tried
LAND_ON_TOP = 0.5  # of a wheel radius: how far past a step's edge the wheels land at least


def best_push_point(
    run: JumpRun, feature: Feature, wheel_radius: float, guess: float, slack: float = 0.0
) -> tuple[float, float, float]:
    """(take-off point m, its :func:`path_clearance` m, its worst clearance within ``slack``)
    among the points within ``PUSH_SEARCH`` of ``guess`` that reach ``feature`` on the
    ground no closer than a wheel radius and come down beyond it (:func:`least_push_point`)
    even ``slack`` m early: the one that keeps the wheels farthest from it even ``slack`` m
    late (the middle of those within a millimetre of it); clearances -inf when no point
    gets them over it (the flight is too short)."""
    return best_push_point_of(((run, 0.0),), feature, wheel_radius, guess, slack)


def best_push_point_of(
    paths: Sequence[tuple[JumpRun, float]],
    feature: Feature,
    wheel_radius: float,
    guess: float,
    slack: float = 0.0,
) -> tuple[float, float, float]:
    """:func:`best_push_point` for several robots at once: ``paths`` are their runs, each
    with the offset (m) at which that robot's push starts from the point asked (its own
    odometry and lead); a point's clearance is the least over them, and every one must
    reach the feature on the ground no closer than a wheel radius and come down beyond it."""
    step = PUSH_STEP
    points = guess + np.arange(-PUSH_SEARCH, PUSH_SEARCH + step / 2, step)
    beyond = max(least_push_point(r, feature, wheel_radius) - off for r, off in paths)
    before = feature.start - wheel_radius - max(off for _, off in paths)  # the last on the ground
    points = points[(points >= beyond) & (points <= before)]
    lag = int(round(slack / step))  # points: a take-off ``slack`` late
    if len(points) <= 2 * lag:
        return (guess if not math.isfinite(beyond) else 0.5 * (beyond + before)), -math.inf, -math.inf
    clear = np.array(
        [min(path_clearance(r, float(p) + off, feature, wheel_radius) for r, off in paths) for p in points]
    )
    late = np.concatenate((clear[lag:], np.full(lag, -math.inf)))  # the same take-off slack m late
    robust = np.minimum(clear, late)[lag:]  # candidates that land beyond even slack m early
    best = np.flatnonzero(robust >= robust.max() - 1e-3)
    i = int(best[len(best) // 2]) + lag
    return float(points[i]), float(clear[i]), float(robust[i - lag])


@dataclass(frozen=True)
class RunUp:
    """How a rolling jump starts: speed up along ``speed`` and push when the wheels'
    odometry (from the start) reaches ``push_at`` (m of odometry: :meth:`JumpRun.odometry_at`
    converts; None: ``roll_after`` s after it is squatted and at speed)."""

    speed: SpeedTrajectory
    push_at: float | None = None
    roll_after: float = 0.0  # s at constant speed before a push without a take-off point
    speed_lead: float = 0.0  # s: the take-off point moves back by (measured - lead_speed)
    # times this (the push -> apex time: a faster robot's apex falls farther ahead)
    lead_speed: float | None = None  # m/s of odometry the plan's run had at its push (None: the end speed)
    roll_on: SpeedTrajectory | None = None  # the speed change after the touchdown (its t0: s after it),
    # back from a faster approach to the roll's speed; None: roll on at ``speed.end``


def push_point(c: Crossing, run: JumpRun) -> float:
    """Axle x (m) where the push starts: ``c.push_at``, else so that the apex falls at
    ``c.apex_x``."""
    return c.apex_x - run.apex_distance if c.push_at is None else c.push_at


def check_run_up(run_up: RunUp, settle_time: float, squat_time: float, hold_time: float) -> RunUp:
    """``run_up`` if the robot can reach the speed, squat and hold before it must push
    (the squat and its hold may overlap the speed change, the push may not)."""
    ramp, push_at = run_up.speed, run_up.push_at
    if push_at is None:
        return run_up
    earliest = max(settle_time + squat_time + hold_time, ramp.t_end)  # s
    ready = ramp.distance(earliest) + START_MARGIN  # m
    if push_at < ready:
        raise InputError(
            f"the edge is too close for a run-up at {ramp.end:g} m/s: the push would start "
            f"{push_at:.2f} m ahead, the robot needs {ready:.2f} m to reach the speed and squat; "
            f"move the step or obstacle {ready - push_at + 0.01:.2f} m farther or roll slower"
        )
    return run_up


def first_crossing(
    scene: Scene, speed: float, margin: float, gravity: float, wheel_radius: float
) -> Crossing | None:
    """The crossing of the scene's nearest feature (None on flat ground)."""
    f = scene.next_feature(0.0)
    return None if f is None else crossing(f, speed, margin, gravity, wheel_radius)


PATH_SAMPLES = 200  # points of a stored or interpolated wheel path (push start -> touchdown)


def resample(run: JumpRun, n: int = PATH_SAMPLES) -> JumpRun:
    """``run`` with its path on ``n`` points evenly spaced in time (push start -> touchdown)."""
    if not len(run.travel):
        return run
    s_old = np.linspace(0.0, 1.0, len(run.travel))
    s = np.linspace(0.0, 1.0, n)
    return JumpRun(
        run.apex_distance,
        run.push_time,
        run.apex_time,
        np.interp(s, s_old, run.travel),
        np.interp(s, s_old, run.bottom),
        run.odometry_scale,
        run.ramp_end_x,
        run.ramp_end_travel,
        run.push_speed,
        run.predicted_apex,
    )


def blend(runs: list[JumpRun], weights: list[float]) -> JumpRun:
    """The weighted mean of resampled runs (their paths point by point in normalised time)."""
    rs = [resample(r) for r in runs]
    w = np.asarray(weights, float) / float(np.sum(weights))

    def mean(values) -> float:
        return float(np.dot(w, values))

    return JumpRun(
        mean([r.apex_distance for r in rs]),
        mean([r.push_time for r in rs]),
        mean([r.apex_time for r in rs]),
        np.tensordot(w, np.array([r.travel for r in rs]), axes=1),
        np.tensordot(w, np.array([r.bottom for r in rs]), axes=1),
        mean([r.odometry_scale for r in rs]),
        mean([r.ramp_end_x for r in rs]),
        mean([r.ramp_end_travel for r in rs]),
        None if any(r.push_speed is None for r in rs) else mean([r.push_speed for r in rs]),
        None if any(r.predicted_apex is None for r in rs) else mean([r.predicted_apex for r in rs]),
    )


@dataclass(frozen=True)
class RunGrid:
    """Rolling jumps' runs over a (height m) x (speed m/s) grid, interpolated in both
    (bilinear; their paths point by point in normalised time): a library's take-off
    points without a simulation at jump time."""

    heights: tuple[float, ...]
    speeds: tuple[float, ...]
    runs: tuple[tuple[JumpRun, ...], ...]  # runs[i][j]: heights[i], speeds[j]

    def _bracket(self, xs: tuple[float, ...], x: float, what: str) -> tuple[int, int, float]:
        if len(xs) == 1:
            return 0, 0, 0.0
        if not (xs[0] - 1e-9 <= x <= xs[-1] + 1e-9):
            raise InputError(
                f"{what} {x:g} is outside the library's rolling-jump grid [{xs[0]:g}, {xs[-1]:g}]; "
                f"build the library with --speeds over a wider range"
            )
        i = int(np.clip(np.searchsorted(xs, x) - 1, 0, len(xs) - 2))
        return i, i + 1, float((x - xs[i]) / (xs[i + 1] - xs[i]))

    def at(self, height: float, speed: float) -> JumpRun:
        """The run at ``height`` (m) and ``speed`` (m/s) within the grid."""
        i0, i1, a = self._bracket(self.heights, height, "height")
        j0, j1, b = self._bracket(self.speeds, speed, "speed")
        corners = [self.runs[i0][j0], self.runs[i0][j1], self.runs[i1][j0], self.runs[i1][j1]]
        weights = [(1 - a) * (1 - b), (1 - a) * b, a * (1 - b), a * b]
        return blend(corners, [w + 1e-12 for w in weights])

    def as_dict(self) -> dict:
        def one(r: JumpRun) -> dict:
            r = resample(r)
            return {
                "apex_distance": r.apex_distance,
                "push_time": r.push_time,
                "apex_time": r.apex_time,
                "odometry_scale": r.odometry_scale,
                "ramp_end_x": r.ramp_end_x,
                "ramp_end_travel": r.ramp_end_travel,
                "push_speed": r.push_speed,
                "predicted_apex": r.predicted_apex,
                "travel": [round(float(v), 6) for v in r.travel],
                "bottom": [round(float(v), 6) for v in r.bottom],
            }

        return {
            "heights": list(self.heights),
            "speeds": list(self.speeds),
            "runs": [[one(r) for r in row] for row in self.runs],
        }


def run_grid_from_dict(d: dict) -> RunGrid:
    """:meth:`RunGrid.as_dict` -> RunGrid (KeyError, TypeError or ValueError if malformed)."""

    def one(r: dict) -> JumpRun:
        return JumpRun(
            float(r["apex_distance"]),
            float(r["push_time"]),
            float(r["apex_time"]),
            np.asarray(r["travel"], float),
            np.asarray(r["bottom"], float),
            float(r["odometry_scale"]),
            float(r.get("ramp_end_x", 0.0)),
            float(r.get("ramp_end_travel", 0.0)),
            None if r.get("push_speed") is None else float(r["push_speed"]),
            None if r.get("predicted_apex") is None else float(r["predicted_apex"]),
        )

    heights = tuple(float(h) for h in d["heights"])
    speeds = tuple(float(v) for v in d["speeds"])
    runs = tuple(tuple(one(r) for r in row) for row in d["runs"])
    if len(runs) != len(heights) or any(len(row) != len(speeds) for row in runs):
        raise ValueError("the run grid's shape does not match its heights and speeds")
    return RunGrid(heights, speeds, runs)


def check_one_jump(scene: Scene, speed: float, roll_time: float) -> Scene:
    """``scene`` if the robot meets no second step or obstacle before its run ends: one jump
    per run, over the first feature, then ``roll_time`` s (the landing and the roll after
    it, at most) at ``speed`` m/s; InputError naming the feature it would meet otherwise."""
    feats = scene.features
    if len(feats) < 2:
        return scene
    first, reach = feats[0], feats[0].end + abs(speed) * roll_time
    if isinstance(first, Step):
        reach = math.inf  # the robot rolls on on top of the step
    for f in feats[1:]:
        if f.start < reach:
            raise InputError(
                f"one jump per run: after {type(first).__name__.lower()} {first.label()} the robot would "
                f"roll into {type(f).__name__.lower()} {f.label()}; give it alone, or more than "
                f"{reach - first.end:.1f} m beyond the first"
                + ("" if isinstance(first, Obstacle) else " (no feature can follow a step)")
            )
    return scene
