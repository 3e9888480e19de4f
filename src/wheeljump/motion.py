"""Forward motion references of a rolling robot: a smooth speed change and its limit. Pure.

A :class:`SpeedTrajectory` changes the forward speed from ``start`` to ``end`` (m/s) over
``duration`` s along a minimum-jerk curve, so the acceleration (and the lean it needs)
rises and falls smoothly; it gives the distance covered too, the balance's position
reference. :func:`max_acceleration` is the largest acceleration the robot is asked for:
a share of what the ground's friction and the wheel motors allow, and a lean the balance
holds comfortably (a wheeled inverted pendulum accelerating at ``a`` leans about
``a / g``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheeljump.robot import RobotSpec

MAX_LEAN_ACCELERATION = 0.2  # of g: the largest acceleration asked for (a lean of ~0.24 rad)
FRICTION_SHARE = 0.5  # of the ground friction's acceleration (mu g): the rest is margin
WHEEL_TORQUE_SHARE = 0.5  # of both wheels' torque limit: the rest is for the balance
MIN_SPEED_CHANGE_TIME = 0.3  # s, the shortest speed change
HIGHEST_SPEED = 3.0  # m/s, the fastest roll a command accepts
PEAK_ACCELERATION_FACTOR = 1.875  # a minimum-jerk change of dv over T peaks at 1.875 dv / T


@dataclass(frozen=True)
class SpeedTrajectory:
    """Forward speed ``start`` -> ``end`` (m/s) over ``[t0, t0 + duration]``, minimum jerk;
    constant before and after."""

    start: float = 0.0  # m/s
    end: float = 0.0  # m/s
    t0: float = 0.0  # s
    duration: float = 1.0  # s

    def _s(self, t: float) -> float:
        return min(max((t - self.t0) / self.duration, 0.0), 1.0)

    def at(self, t: float) -> tuple[float, float, float, float]:
        """(speed m/s, acceleration m/s^2, jerk m/s^3, snap m/s^4) at time ``t`` (s)."""
        s, dv, T = self._s(t), self.end - self.start, self.duration
        if s <= 0.0 or s >= 1.0:
            return (self.start if s <= 0.0 else self.end), 0.0, 0.0, 0.0
        v = self.start + dv * s**3 * (10 - 15 * s + 6 * s * s)
        a = dv * 30 * s * s * (1 - s) ** 2 / T
        j = dv * 60 * s * (1 - s) * (1 - 2 * s) / (T * T)
        snap = dv * 60 * (1 - 6 * s + 6 * s * s) / T**3
        return v, a, j, snap

    def distance(self, t: float) -> float:
        """Distance (m) covered from ``t0`` to ``t`` (negative before ``t0``)."""
        if t <= self.t0:
            return self.start * (t - self.t0)
        s, T, dv = self._s(t), self.duration, self.end - self.start
        ramp = self.start * s * T + dv * T * s**4 * (2.5 - 3 * s + s * s)
        return ramp + self.end * max(0.0, t - self.t0 - T)

    @property
    def t_end(self) -> float:
        """s, when the end speed is reached."""
        return self.t0 + self.duration


def max_acceleration(spec: RobotSpec) -> float:
    """The largest forward acceleration (m/s^2) a speed change asks of ``spec``."""
    g = spec.gravity
    friction = FRICTION_SHARE * spec.ground.friction * g
    torque = (
        WHEEL_TORQUE_SHARE * 2 * spec.actuators.wheel_torque_limit / (spec.total_mass * spec.wheel.radius)
    )
    return min(MAX_LEAN_ACCELERATION * g, friction, torque)


def speed_change(spec: RobotSpec, start: float, end: float, t0: float) -> SpeedTrajectory:
    """The quickest minimum-jerk change ``start`` -> ``end`` (m/s) from ``t0`` (s) within
    :func:`max_acceleration`."""
    duration = max(
        MIN_SPEED_CHANGE_TIME, PEAK_ACCELERATION_FACTOR * abs(end - start) / max_acceleration(spec)
    )
    return SpeedTrajectory(start, end, t0, duration)


def check_speed(speed: float, option: str = "--speed", highest: float = HIGHEST_SPEED) -> float:
    """``speed`` (m/s) if finite and within ``[-highest, highest]``; InputError otherwise."""
    from wheeljump.errors import InputError

    if isinstance(speed, bool) or not math.isfinite(speed) or abs(speed) > highest:
        raise InputError(f"{option} must be a forward speed in [-{highest:g}, {highest:g}] m/s, got {speed}")
    return float(speed)
