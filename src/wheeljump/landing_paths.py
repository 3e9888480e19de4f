"""The soft landing's leg paths: the descent to a velocity-matched touchdown, and the stop. No MuJoCo.

- :class:`Glide`: from the apex, the least-jerk move to the touchdown length, arriving at the
  matched retraction rate (the soft landing's first choice);
- :class:`Approach`: a quintic extension, a hold and a matched retraction (when no glide fits
  the knees' limits);
- :class:`Stroke`: after touchdown, the deceleration that stops the body within the leg's
  stroke, its ramps within the knees' slew limit.

Glides and approaches are leg length references in time (:class:`~wheeljump.laws.LegTrajectory`:
``at`` and ``accel``), as a :class:`~wheeljump.postures.HeightTrajectory` is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wheeljump import kinematics
from wheeljump.postures import HeightTrajectory


@dataclass(frozen=True)
class Stroke:
    """The planned stop of the body after touchdown: a deceleration that ramps up over
    ``ramp`` s, holds, and ramps down over ``ramp`` s, sized so that the body, falling at
    ``speed`` (m/s), stops within ``distance`` (m) of leg compression.

    A constant deceleration over the whole stroke is the gentlest stop the stroke allows
    (the leg force ``M g (1 + v^2 / 2 g D)``); the ramps keep the knee torque within the
    plan's slew limit.
    """

    speed: float  # m/s, >= 0
    distance: float  # m, > 0
    ramp: float  # s

    @property
    def deceleration(self) -> float:
        """Peak deceleration ``a`` (m/s^2). The trapezoid (ramps ``r``, hold ``h``) loses the
        speed ``v = a (h + r)`` over ``T = h + 2 r``; being symmetric, it covers ``v T / 2 =
        v^2 / 2 a + v r / 2``, which is set to the distance."""
        v, d, r = self.speed, self.distance, self.ramp
        if v <= 0.0:
            return 0.0
        return v * v / (2.0 * max(d - 0.5 * v * r, 1e-6))

    @property
    def duration(self) -> float:
        """Touchdown to rest (s)."""
        a = self.deceleration
        if a <= 0.0:
            return 0.0
        return self.speed / a + self.ramp

    def at(self, t: float) -> tuple[float, float, float]:
        """(compression m, its rate m/s, the deceleration m/s^2) ``t`` s after touchdown."""
        a, r, T = self.deceleration, self.ramp, self.duration
        v = self.speed
        t = min(max(t, 0.0), T)

        def decel(u: float) -> float:
            if r <= 0.0:
                return a
            return a * min(1.0, u / r, (T - u) / r)

        # The speed lost and the distance, integrated in closed form per segment.
        if r <= 0.0:
            lost = a * t
            dist = v * t - 0.5 * a * t * t
            return dist, v - lost, decel(t)
        t1, t2 = min(t, r), min(max(t - r, 0.0), T - 2 * r)
        t3 = max(t - (T - r), 0.0)
        # ramp up: a u / r
        lost1 = 0.5 * a * t1 * t1 / r
        dist1 = v * t1 - a * t1**3 / (6 * r)
        v1 = v - lost1
        lost2 = a * t2
        dist2 = v1 * t2 - 0.5 * a * t2 * t2
        v2 = v1 - lost2
        # ramp down: a (1 - u / r)
        lost3 = a * t3 - 0.5 * a * t3 * t3 / r
        dist3 = v2 * t3 - 0.5 * a * t3 * t3 + a * t3**3 / (6 * r)
        return dist1 + dist2 + dist3, max(v2 - lost3, 0.0), decel(t)


@dataclass(frozen=True)
class Approach:
    """The leg from the apex to a velocity-matched touchdown: a quintic extension from the
    apex to the approach length, a hold, then a retraction that reaches the touchdown
    length at the predicted touchdown time moving at ``touchdown_rate`` (m/s, < 0: the
    wheels rise against the fall), continued at that rate for ``overrun`` s if the ground
    comes late."""

    extension: HeightTrajectory  # apex -> approach length
    touchdown_length: float  # m
    touchdown_rate: float  # m/s
    touchdown_time: float  # s
    retract_time: float  # s
    overrun: float = 0.03  # s

    @property
    def approach_length(self) -> float:
        return self.extension.end

    def _retraction(self, t: float) -> tuple[float, float, float]:
        tau = self.touchdown_time - t  # s before touchdown: the retraction run backwards
        x0, v0, x1, T = self.touchdown_length, -self.touchdown_rate, self.approach_length, self.retract_time
        x, dx = kinematics.quintic(x0, v0, x1, T, tau)
        return x, -dx, kinematics.quintic_accel(x0, v0, x1, T, tau)

    def at(self, t: float) -> tuple[float, float]:
        if t < self.touchdown_time - self.retract_time:
            return self.extension.at(t)
        if t <= self.touchdown_time:
            x, v, _ = self._retraction(t)
            return x, v
        u = min(t - self.touchdown_time, self.overrun)
        return (
            self.touchdown_length + self.touchdown_rate * u,
            self.touchdown_rate if u < self.overrun else 0.0,
        )

    def accel(self, t: float) -> float:
        if t < self.touchdown_time - self.retract_time:
            return self.extension.accel(t)
        if t <= self.touchdown_time:
            return self._retraction(t)[2]
        return 0.0


@dataclass(frozen=True)
class Glide:
    """The leg from the apex to a velocity-matched touchdown: it holds ``start`` (m), then
    moves on the least-jerk path (:func:`kinematics.least_jerk_profile`: the jerk, and with
    it the inertial torque's slew, least) to ``end`` (m) at ``end_time`` (s), arriving at
    ``rate`` (m/s, < 0: the wheels rise against the fall) without acceleration, and goes on
    at that rate for ``overrun`` s while the ground has not come."""

    start: float  # m
    end: float  # m
    rate: float  # m/s
    end_time: float  # s
    duration: float  # s, of the move
    overrun: float  # s

    def profile(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(length m, rate m/s, acceleration m/s^2) at the times ``t`` (s)."""
        t = np.asarray(t, dtype=float)
        u = t - (self.end_time - self.duration)
        delta = self.end - self.start
        x, v, a = kinematics.least_jerk_profile(self.start, delta, self.rate, self.duration, u)
        after = np.clip(t - self.end_time, 0.0, self.overrun)
        going = (t > self.end_time) & (t - self.end_time < self.overrun)
        x = np.where(t > self.end_time, self.end + self.rate * after, x)
        v = np.where(t > self.end_time, np.where(going, self.rate, 0.0), v)
        return x, v, np.where(t > self.end_time, 0.0, a)

    def at(self, t: float) -> tuple[float, float]:
        x, v, _ = self.profile(np.array([t]))
        return float(x[0]), float(v[0])

    def accel(self, t: float) -> float:
        return float(self.profile(np.array([t]))[2][0])


__all__ = ["Approach", "Glide", "Stroke"]
