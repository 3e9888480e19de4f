"""Validation of a robot spec: every key's valid range and the cross-field checks.

:func:`validate` runs on every :class:`~wheeljump.robot.RobotSpec` made; its errors are one
line that names the TOML key, its valid range and the value given.
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import TYPE_CHECKING, Any

from wheeljump.errors import InputError

if TYPE_CHECKING:
    from wheeljump.robot import RobotSpec

SECTIONS = ("body", "leg", "wheel", "actuators", "ground", "sim")  # the spec's TOML tables

# (key, lower bound, lower inclusive, upper bound); everything positive unless listed here
NONNEGATIVE = {
    "hip_damping",
    "knee_damping",
    "wheel_damping",
    "joint_friction",
    "thigh_mass",
    "calf_mass",
    "knee_motor_mass",
    "axle_mass",
    "motor_delay",
    "torque_time_constant",
}
# Drive fields a spec's hash leaves out at their default (0): older plans and studies keep loading
HASH_OPTIONAL = {"motor_delay": 0.0, "torque_time_constant": 0.0}
MAX_DRIVE_TIME = 0.1  # s, motor_delay and torque_time_constant must be below this


# Fields of the richer contract: optional, written only when they differ from their default,
# so a spec without them has the same dict, hash and model as before they existed.
OPTIONAL: dict[str, set[str]] = {
    "body": {"com_offset", "imu_position"},
    "leg": {
        "thigh_com",
        "thigh_inertia",
        "calf_com",
        "calf_inertia",
        "hip_range",
        "knee_range",
        "knee_direction",
        "thigh_envelope",
        "calf_envelope",
    },
    "wheel": {"inertia"},
    "actuators": {"hip_armature", "knee_armature", "wheel_armature"}
    | {
        f"{group}_{curve}"
        for group in ("hip", "knee", "wheel")
        for curve in ("peak_torque", "derate_speed", "no_load_speed")
    },
}
PAIRS = {"com_offset", "imu_position", "hip_range", "knee_range"}  # [a, b] lists in TOML
ENVELOPES = {"thigh_envelope", "calf_envelope"}  # [[along, forward, radius], ...] lists in TOML
MAX_ENVELOPE_POINTS = 1000  # per link: a mesh's hull, projected on the sagittal plane, has far fewer
NONNEGATIVE |= {
    "hip_armature",
    "knee_armature",
    "wheel_armature",
    "thigh_com",
    "thigh_inertia",
    "calf_com",
    "calf_inertia",
    "inertia",
    "hip_derate_speed",
    "knee_derate_speed",
    "wheel_derate_speed",
}
# Speeds where a torque reaches zero: > 0, and inf means never
ZERO_TORQUE_SPEEDS = {"joint_speed_limit", "hip_no_load_speed", "knee_no_load_speed", "wheel_no_load_speed"}
KNEE_DIRECTIONS = ("forward", "backward")


def check_optional(section: str, key: str, value: Any) -> Any:
    """Validate one field of the richer contract (None: left out); returns it as stored."""
    name = f"[{section}] {key}"
    if value is None:
        return None
    if key == "knee_direction":
        if value not in KNEE_DIRECTIONS:
            raise InputError(f"{name} must be one of {', '.join(KNEE_DIRECTIONS)}, got {value!r}")
        return value
    if key in ENVELOPES:
        return check_envelope(name, value)
    if key in PAIRS:
        if not isinstance(value, tuple | list) or len(value) != 2:
            raise InputError(f"{name} must be [a, b], got {value!r}")
        pair = []
        for v in value:
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise InputError(f"{name} must be two finite numbers, got {value!r}")
            pair.append(float(v))
        if key in ("hip_range", "knee_range") and not pair[0] < pair[1]:
            raise InputError(f"{name} must be [low, high] with low < high (rad), got {value!r}")
        if key == "knee_range" and not (0 <= pair[0] and pair[1] <= math.pi):
            raise InputError(f"{name} must lie within [0, pi] rad of bend, got {value!r}")
        return tuple(pair)
    return check_number(section, key, value)


def check_envelope(name: str, value: Any) -> tuple[tuple[float, float, float], ...]:
    """A link's collision envelope: a list of [along, forward, radius] points (m, radius >= 0)."""
    form = "a list of [along, forward, radius] points in m"
    if not isinstance(value, tuple | list):
        raise InputError(f"{name} must be {form}, got {value!r}")
    if len(value) > MAX_ENVELOPE_POINTS:
        raise InputError(f"{name} must have at most {MAX_ENVELOPE_POINTS} points, got {len(value)}")
    points = []
    for i, point in enumerate(value):
        if not isinstance(point, tuple | list) or len(point) != 3:
            raise InputError(f"{name} point {i} must be [along, forward, radius] in m, got {point!r}")
        for v in point:
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise InputError(f"{name} point {i} must be three finite numbers (m), got {point!r}")
        if point[2] < 0:
            raise InputError(f"{name} point {i} must have a radius >= 0 m, got {point[2]!r}")
        points.append((float(point[0]), float(point[1]), float(point[2])))
    return tuple(points)


def check_number(section: str, key: str, value: Any) -> float:
    name = f"[{section}] {key}"
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if math.isnan(v):
        raise InputError(f"{name} must be a number, got NaN")
    if key in ZERO_TORQUE_SPEEDS:
        if not v > 0:
            raise InputError(f"{name} must be > 0 rad/s (or inf for no limit), got {v}")
        return v
    if math.isinf(v):
        raise InputError(f"{name} must be finite, got {v}")
    if key in HASH_OPTIONAL:
        if not 0.0 <= v < MAX_DRIVE_TIME:
            raise InputError(f"{name} must be in [0, {MAX_DRIVE_TIME:g}) s, got {v:g}")
    elif key in NONNEGATIVE:
        if v < 0:
            raise InputError(f"{name} must be >= 0, got {v}")
    elif not v > 0:
        raise InputError(f"{name} must be > 0, got {v}")
    return v


def validate(spec: RobotSpec) -> None:
    """Raise :class:`InputError` naming the key and its valid range if the spec is invalid."""
    for section in SECTIONS:
        part = getattr(spec, section)
        for f in fields(part):
            value = getattr(part, f.name)
            if f.name in OPTIONAL.get(section, ()):
                check_optional(section, f.name, value)
            elif f.name == "size":
                if not isinstance(value, tuple | list) or len(value) != 3:
                    raise InputError(f"[body] size must be [x, y, z] in m, got {value!r}")
                for v in value:
                    check_number(section, "size", v)
            else:
                check_number(section, f.name, value)
    check_number("robot", "gravity", spec.gravity)
    lg, wh = spec.leg, spec.wheel
    reach = lg.thigh_length + lg.calf_length
    shortest = abs(lg.thigh_length - lg.calf_length)
    if lg.min_length <= shortest or lg.min_length >= reach:
        raise InputError(
            f"[leg] min_length must be in ({shortest:g}, {reach:g}) m (the leg's reach), "
            f"got {lg.min_length:g}"
        )
    if lg.min_length < wh.radius:
        raise InputError(
            f"[leg] min_length must be >= [wheel] radius ({wh.radius:g} m) so a tucked wheel "
            f"stays clear of the body, got {lg.min_length:g}"
        )
    if lg.thigh_mass + lg.knee_motor_mass <= 0:
        raise InputError(
            "[leg] thigh_mass + knee_motor_mass must be > 0 kg: the thigh is a "
            "moving body and needs mass, got 0"
        )
    if lg.calf_mass + wh.axle_mass <= 0:
        raise InputError(
            "[leg] calf_mass + [wheel] axle_mass must be > 0 kg: the calf is a "
            "moving body and needs mass, got 0"
        )
    if lg.hip_spacing <= wh.width:
        raise InputError(
            f"[leg] hip_spacing must be > [wheel] width ({wh.width:g} m), got {lg.hip_spacing:g}"
        )
    validate_rich(spec)
    if spec.sim.timestep > 0.005:
        raise InputError(f"[sim] timestep must be in (0, 0.005] s, got {spec.sim.timestep:g}")
    if spec.ground.friction > 10:
        raise InputError(f"[ground] friction must be in (0, 10], got {spec.ground.friction:g}")
    # The leg must reach the ground with a usable stance range above its tuck length.
    if reach - lg.min_length < 0.05:
        raise InputError(
            f"[leg] thigh_length + calf_length ({reach:g} m) must exceed min_length "
            f"({lg.min_length:g} m) by at least 0.05 m for the leg to reach the ground and squat"
        )


def validate_rich(spec: RobotSpec) -> None:
    """Cross-field checks of the richer contract's fields."""
    lg = spec.leg
    if lg.thigh_com is not None and lg.thigh_com > lg.thigh_length:
        raise InputError(
            f"[leg] thigh_com must be in [0, thigh_length = {lg.thigh_length:g}] m, got {lg.thigh_com:g}"
        )
    if lg.calf_com is not None and lg.calf_com > lg.calf_length:
        raise InputError(
            f"[leg] calf_com must be in [0, calf_length = {lg.calf_length:g}] m, got {lg.calf_com:g}"
        )
    for group in ("hip", "knee", "wheel"):
        check_torque_speed(spec, group)
    imu, half = spec.body.imu_position, (0.5 * spec.body.size[0], 0.5 * spec.body.size[2])  # m
    if imu is not None and not (abs(imu[0]) <= half[0] and abs(imu[1]) <= half[1]):
        raise InputError(
            f"[body] imu_position must lie within the body's box, |x| <= {half[0]:g} m and "
            f"|z| <= {half[1]:g} m from its CoM, got [{imu[0]:g}, {imu[1]:g}]"
        )
    if spec.body.com_offset is not None and spec.body.com_offset[1] <= 0:
        raise InputError(
            "[body] com_offset z must be > 0 m (the body's CoM above the hip axis), "
            f"got {spec.body.com_offset[1]:g}"
        )


def check_torque_speed(spec: RobotSpec, group: str) -> None:
    """The torque-speed curve of ``group``: the peak at least the continuous torque, and
    derating that starts below the no-load speed."""
    act = spec.actuators
    curve = act.torque_speed(group)
    limit = getattr(act, f"{group}_torque_limit")
    if curve.peak_torque < limit:
        raise InputError(
            f"[actuators] {group}_peak_torque must be >= {group}_torque_limit "
            f"(the continuous torque, {limit:g} N·m), got {curve.peak_torque:g}"
        )
    if getattr(act, f"{group}_derate_speed") is None:
        return
    if not math.isfinite(curve.no_load_speed):
        also = "" if group == "wheel" else " or joint_speed_limit"
        raise InputError(
            f"[actuators] {group}_derate_speed needs a finite {group}_no_load_speed{also} "
            "(rad/s, where the torque reaches zero)"
        )
    if curve.derate_speed >= curve.no_load_speed:
        raise InputError(
            f"[actuators] {group}_derate_speed must be < the no-load speed "
            f"({curve.no_load_speed:g} rad/s), got {curve.derate_speed:g}"
        )
