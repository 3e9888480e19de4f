"""The search space of BOTP, derived from the robot spec, its warm start and ``to_params``.

Every bound is a dimensionless fraction of one of the spec's own scales, so the space
follows the robot:

- leg lengths: fractions of the leg's stroke ``[min_length, max_length]``; the answer's
  tuck keeps ``TRIM_RESERVE`` of it above ``min_length`` (:func:`tuck_floor`);
- times: of the leg's fall time ``sqrt(max_length / g)`` (s); the shortest tuck is
  also the one whose quintic keeps the knee within its speed limit;
- the raw take-off speed: of ``sqrt(g max_length)`` (m/s); the narrowed one is
  relative to the refined W-JBD model's (``SPEED_BAND``);
- the sigmoid's steepness: capped so its rise stays within the knee command's slew
  limit at the knee torque limit; spline knots are fractions of that torque limit.

Bounds are rounded to a grid (1 mm, 1 ms, 0.01 m/s): a bound finer than that means
nothing physically, and the rounding keeps the space the same number for the same
robot whatever the float noise of its spec. On the default robot the fractions give
the space BOTP was tuned on: squat 0.13-0.30 m, tuck 0.10-0.30 m, tuck time 0.06-0.35 s,
push duration 0.04-0.20 s, raw speed 1-5 m/s, warm-start squat 0.20 m.
"""

from __future__ import annotations

import math
from dataclasses import replace

from wheeljump import kinematics, plans, wjbd
from wheeljump.controller import ControllerConfig
from wheeljump.errors import InputError
from wheeljump.leg_range import at_share, shortest_leg, squat_length, stance_length
from wheeljump.robot import RobotSpec

from ._settings import SPEED_BAND

SQUAT_FLOOR = 0.088  # of the leg stroke above min_length: the deepest take-off posture searched
TRIM_RESERVE = 0.06  # of the stroke: the answer's tuck keeps this much above min_length
TUCK_TIME = (0.283, 1.653)  # tuck duration, in fall times sqrt(max_length / g)
PUSH_DURATION = (0.189, 0.944)  # spline push to its last knot, in fall times
RAW_SPEED = (0.481, 2.407)  # raw take-off speed, in units of sqrt(g max_length)
STEEPNESS = (2.0, 20.0)  # the original's range of the sigmoid's a (dimensionless)
STEEPNESS_SLEW_SHARE = 0.4  # steepest rise as a share of the slew limit per torque limit
KNOTS = (0.2, 1.0)  # spline knots, fractions of the knee torque limit
WARM_STEEPNESS = 8.0
WARM_KNOTS = (0.6, 0.9, 1.0, 1.0)
WARM_TUCK_TIMES = (0.378, 0.944)  # fast tuck of the paper's posture, slow deep tuck (fall times)
WARM_PUSH_DURATION = 0.378  # fall times
DEEP_TUCK = 0.6  # the slow warm start tucks to this share of the squat length
WARM_CARRY = 0.5  # a robust study's warm start: half the leg's tracking error carried to the apex
SPEED_XTOL = 2e-3  # m/s, tolerance of the W-JBD speed solve (0.1 % of a 2 m/s take-off)


def _mm(x: float) -> float:
    return round(x, 3)


def fall_time(spec: RobotSpec) -> float:
    """``sqrt(max_length / g)`` (s): the time scale of the searched durations."""
    return math.sqrt(spec.max_length / spec.gravity)


def leg_range(spec: RobotSpec) -> tuple[float, float, float]:
    """(deepest squat, longest squat or tuck, warm-start squat) in m."""
    top = _mm(stance_length(spec))  # the rest of the stroke is the push's
    return _mm(at_share(spec, SQUAT_FLOOR)), top, _mm(squat_length(spec))


def tuck_floor(spec: RobotSpec) -> float:
    """The shortest tuck BOTP ships (m): ``TRIM_RESERVE`` of the stroke above ``min_length``.

    A plan that tucks to ``min_length`` leaves its flight's trim nothing to lift with:
    replayed on a robot that leaves low (heavier legs, a slower drive) it can only fall
    short. The space still reaches ``min_length`` (bounds moved there move every study's
    search, and at 0.2 m on the default robot BOTP then found a deeper, cheaper tuck whose
    short descent the soft landing could not glide: 4.8 against 2.9 body weights); an
    answer below the floor is moved up to it (:func:`~wheeljump.botp.optimize`)."""
    return _mm(at_share(spec, TRIM_RESERVE))


def _tuck_time_range(spec: RobotSpec, top: float) -> tuple[float, float]:
    t = fall_time(spec)
    lo, hi = _mm(TUCK_TIME[0] * t), _mm(TUCK_TIME[1] * t)
    speed = spec.actuators.torque_speed("knee").no_load_speed  # rad/s, where the knee's torque is 0
    if math.isfinite(speed) and speed > 0:  # the quintic's peak knee rate within it
        travel = abs(kinematics.knee_angle(spec, shortest_leg(spec)) - kinematics.knee_angle(spec, top))
        lo = max(lo, _mm(kinematics.MIN_JERK_PEAK * travel / speed))
    return min(lo, _mm(0.5 * hi)), hi


def search_space(
    spec: RobotSpec, profile: str, narrowed: bool = True, robust: bool = False
) -> dict[str, tuple[float, float]]:
    """Bounds of every searched parameter (SI), in a fixed order (see the module docstring).

    A robust study (``robust``) also searches the plan's ``tracking_carry``: on the nominal
    robot the flight's trims hit their targets whatever it is (they are its own
    predictions), so only perturbed robots tell what it should be. Its tucks start at
    :func:`tuck_floor`: its robots then fly the tucks it ships (a tuck below the floor,
    moved up after the study, trims its robots otherwise than the study measured)."""
    floor, top, _ = leg_range(spec)
    t = fall_time(spec)
    space: dict[str, tuple[float, float]] = {}
    if narrowed:
        space["speed_ratio"] = (-SPEED_BAND, SPEED_BAND)
    else:
        v = math.sqrt(spec.gravity * spec.max_length)
        space["takeoff_speed"] = (round(RAW_SPEED[0] * v, 2), round(RAW_SPEED[1] * v, 2))  # m/s
    if profile == "sigmoid":
        top_a = min(
            STEEPNESS[1], STEEPNESS_SLEW_SHARE * plans.SMOOTH_TORQUE_RATE / spec.actuators.knee_torque_limit
        )
        space["steepness"] = (min(STEEPNESS[0], 0.5 * top_a), top_a)
    else:
        for i in range(1, 5):
            space[f"knot{i}"] = KNOTS
        space["duration"] = (_mm(PUSH_DURATION[0] * t), _mm(PUSH_DURATION[1] * t))  # s
    space["squat_length"] = (floor, top)
    space["tuck_length"] = (tuck_floor(spec) if robust else shortest_leg(spec), top)
    space["tuck_time"] = _tuck_time_range(spec, top)  # s, after the brake
    if robust:
        space["tracking_carry"] = plans.TRACKING_CARRY_RANGE
    return check_space(space)


def check_space(space: dict[str, tuple[float, float]]) -> dict[str, tuple[float, float]]:
    """``space``, or an InputError naming the first empty range (a robot the space misfits)."""
    for k, (lo, hi) in space.items():
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise InputError(
                f"the BOTP search space of this robot is empty: {k} has low {lo:g} "
                f">= high {hi:g}; check the robot's [leg] and [actuators] values"
            )
    return space


def _clip(x: float, bounds: tuple[float, float]) -> float:
    return min(max(x, bounds[0]), bounds[1])


def clip_to_space(space: dict[str, tuple[float, float]], x: dict[str, float]) -> dict[str, float]:
    """Searched values ``x`` with each one clipped into its range of ``space``."""
    return {k: _clip(v, space[k]) for k, v in x.items()}


def warm_start(spec: RobotSpec, profile: str, robust: bool = False) -> list[dict[str, float]]:
    """Model-derived first trials: the paper's posture (tuck back to the squat), then a
    deeper, slower tuck (a slow tuck costs less flight work: kinetic energy of the legs
    ~ 1/T^2). The take-off speed is the model's (ratio 0). Each value lies in the space."""
    space = search_space(spec, profile, robust=robust)
    _, _, squat = leg_range(spec)
    t = fall_time(spec)
    if profile == "sigmoid":
        shape = {"steepness": _clip(WARM_STEEPNESS, space["steepness"])}
    else:
        shape = {f"knot{i + 1}": k for i, k in enumerate(WARM_KNOTS)}
        shape["duration"] = _clip(_mm(WARM_PUSH_DURATION * t), space["duration"])
    fast, slow = (_clip(_mm(f * t), space["tuck_time"]) for f in WARM_TUCK_TIMES)
    deep = max(space["tuck_length"][0], DEEP_TUCK * squat)
    carry = {"tracking_carry": WARM_CARRY} if robust else {}
    return [
        {"speed_ratio": 0.0, **shape, "squat_length": squat, "tuck_length": tuck, "tuck_time": t, **carry}
        for tuck, t in ((squat, fast), (deep, slow))
    ]


def to_params(
    spec: RobotSpec, height: float, profile: str, x: dict[str, float], guess: float | None = None
) -> plans.BotpParams:
    """Searched values -> absolute plan parameters (solves the W-JBD speed if narrowed;
    ``guess``, m/s, speeds the solve up without changing its answer beyond ``SPEED_XTOL``)."""
    shape = {k: x[k] for k in x if k == "steepness" or k.startswith("knot") or k == "duration"}
    squat, tuck, tuck_time = x["squat_length"], x["tuck_length"], x["tuck_time"]
    base = plans.BotpParams(profile, 1.0, squat, tuck, squat, shape, tuck_time)
    base = replace(base, tracking_carry=x.get("tracking_carry", 0.0))
    if "takeoff_speed" in x:
        return replace(base, takeoff_speed=x["takeoff_speed"])
    if guess is None:  # the printed model's speed for this tuck: a bracket, not the answer
        guess = 0.8 * wjbd.paper_takeoff_speed(spec, height, 0.9 * spec.max_length, tuck)
    v_model = wjbd.solve_takeoff_speed(
        spec,
        lambda v: plans.make_profile(spec, replace(base, takeoff_speed=v)),
        height,
        squat,
        tuck,
        tuck_time,
        xtol=SPEED_XTOL,
        brake_time=ControllerConfig.brake_time,
        guess=guess,
    )
    return replace(base, takeoff_speed=v_model * (1.0 + x["speed_ratio"]))
