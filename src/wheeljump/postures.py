"""Leg references of the controller: squat-constraint postures and leg length trajectories.

No MuJoCo here. :class:`PostureTable` tabulates, over leg length, the posture
that keeps the hip->axle line under the CoM with the body upright (the squat
constraint of :mod:`kinematics`), for fast interpolation every control step;
:class:`HeightTrajectory` is a smooth leg length change (a quintic).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from functools import lru_cache

from wheeljump import kinematics
from wheeljump.robot import RobotSpec

SLOPE_STEP = 1e-4  # rad, the knee-angle step of upright_hip_slope's difference


class PostureTable:
    """Squat-constraint postures tabulated over leg length (fast interpolation)."""

    def __init__(self, spec: RobotSpec, n: int = 241) -> None:
        self.spec = spec
        lo, hi = 0.98 * spec.leg.min_length, 0.999 * spec.max_length
        self.lengths = [lo + (hi - lo) * i / (n - 1) for i in range(n)]
        post = [kinematics.inverse(spec, length) for length in self.lengths]
        self.q_hip = [p.q_hip for p in post]
        self.q_knee = [p.q_knee for p in post]
        self.leg_angle = [p.leg_angle for p in post]
        # Per segment i (from lengths[i - 1] to lengths[i]; index 0 unused): its length (m)
        # and the slopes dq_hip/dL, dq_knee/dL (rad/m).
        ls = self.lengths
        self._dl = [0.0] + [ls[i] - ls[i - 1] for i in range(1, n)]
        self._dh = [0.0] + [(self.q_hip[i] - self.q_hip[i - 1]) / self._dl[i] for i in range(1, n)]
        self._dk = [0.0] + [(self.q_knee[i] - self.q_knee[i - 1]) / self._dl[i] for i in range(1, n)]
        # (length, at(length)) of the last at() call: a flight step asks for the same length
        # up to three times (a pure function, so the same answer)
        self._last_at: tuple[float, tuple[float, float, float, float]] = (math.nan, (0.0, 0.0, 0.0, 0.0))

    def _segment(self, length: float) -> tuple[int, float]:
        """(index i of the segment's upper end, fraction in it), clamped."""
        ls = self.lengths
        i = min(max(bisect.bisect_right(ls, length), 1), len(ls) - 1)
        return i, min(max((length - ls[i - 1]) / self._dl[i], 0.0), 1.0)

    def leg_angle_at(self, length: float) -> float:
        """Balanced leg angle (rad) at ``length`` (m)."""
        i, s = self._segment(length)
        a = self.leg_angle
        return a[i - 1] + s * (a[i] - a[i - 1])

    def upright_hip(self, q_knee: float) -> float:
        """Hip angle (rad) that puts the hip->axle line at the balanced leg angle for knee
        angle ``q_knee`` (rad), with the body upright."""
        spec = self.spec
        balanced = self.leg_angle_at(kinematics.leg_length(spec, q_knee))
        return kinematics.hip_angle_for_leg_angle(spec, q_knee, balanced, 0.0)

    def upright_hip_slope(self, q_knee: float) -> float:
        """d(upright_hip)/d(q_knee) at ``q_knee`` (rad/rad), a central difference over
        :data:`SLOPE_STEP` (the table is piecewise linear in leg length)."""
        up = self.upright_hip
        return (up(q_knee + SLOPE_STEP) - up(q_knee - SLOPE_STEP)) / (2.0 * SLOPE_STEP)

    def at(self, length: float) -> tuple[float, float, float, float]:
        """(q_hip, q_knee, dq_hip/dL, dq_knee/dL) at ``length`` (clamped to the table)."""
        last_length, last = self._last_at
        if length == last_length:
            return last
        i, s = self._segment(length)
        dh, dk, dl = self._dh[i], self._dk[i], self._dl[i]
        posture = self.q_hip[i - 1] + s * dh * dl, self.q_knee[i - 1] + s * dk * dl, dh, dk
        self._last_at = (length, posture)
        return posture


@lru_cache(maxsize=32)
def posture_table(spec: RobotSpec) -> PostureTable:
    """The (read-only) posture table of ``spec``, built once per spec."""
    return PostureTable(spec)


@dataclass
class HeightTrajectory:
    """Smooth leg length change from ``start`` (moving at ``start_rate``) to ``end`` at rest,
    over ``[t0, t0 + duration]``: a quintic with zero acceleration at both ends (minimum
    jerk when ``start_rate`` is 0)."""

    start: float  # m
    end: float  # m
    t0: float = 0.0  # s
    duration: float = 1.0  # s
    start_rate: float = 0.0  # m/s

    def at(self, t: float) -> tuple[float, float]:
        """(length m, rate m/s)."""
        return kinematics.quintic(self.start, self.start_rate, self.end, self.duration, t - self.t0)

    def accel(self, t: float) -> float:
        """Length acceleration (m/s^2)."""
        return kinematics.quintic_accel(self.start, self.start_rate, self.end, self.duration, t - self.t0)

    def then(self, end: float, t: float, duration: float) -> HeightTrajectory:
        """A change from this trajectory's length at ``t`` (s) to ``end`` (m), at rest, over
        ``duration`` (s) from ``t``."""
        current, _ = self.at(t)
        return HeightTrajectory(current, end, t, duration)
