"""The soft landing's leg paths: the descent to a velocity-matched touchdown, and the stop. No MuJoCo.

- :class:`Glide`: from the apex, the least-jerk move to the touchdown length, arriving at the
  matched retraction rate (the soft landing's first choice);
- :class:`Approach`: a quintic extension, a hold and a matched retraction (when no glide fits
  the knees' limits);
- :class:`DescentPlanner`: the choice among them at the apex, from the touchdown the
  controller predicts (:func:`touchdown_at`): the plan's glide, a degraded one, an approach,
  or the compliant extension;
- :class:`Stroke`: after touchdown, the deceleration that stops the body within the leg's
  stroke, its ramps within the knees' slew limit.

Glides and approaches are leg length references in time (:class:`~wheeljump.laws.LegTrajectory`:
``at`` and ``accel``), as a :class:`~wheeljump.postures.HeightTrajectory` is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from wheeljump import kinematics, leg_range
from wheeljump.postures import HeightTrajectory

if TYPE_CHECKING:
    from wheeljump.laws import LawContext, LegTrajectory
    from wheeljump.robot import RobotSpec

LANDING_FLOOR = 0.15  # of the legs above the stroke's shortest: the shortest leg a soft landing plans
STROKE_SHARE = 0.8  # of the stroke from touchdown to LANDING_FLOOR the planned stop uses
MIN_EXTEND_SHARE = 0.4  # of extend_time: the shortest extension before an approach's touchdown
MIN_RETRACT_SHARE = 0.25  # of the plan's retract_time: the shortest retraction (else none)
GLIDE_TORQUE_SHARE = 0.8  # of the knee torque limit: the most the glide's inertial feed-forward asks
GLIDE_SLEW_SHARE = 0.8  # of the plan's knee torque slew limit: the steepest that feed-forward gets
GLIDE_BISECTIONS = 7  # halvings of the degradation searched, if the plan's glide cannot be flown
EARLY_TOUCHDOWN = 0.010  # s, how much earlier than predicted a touchdown may come (the leg's lag)
TOUCHDOWN_MARGIN = 0.015  # s, the matched retraction before the predicted touchdown (it may come early)
OVERRUN_TIME = 0.03  # s, the matched retraction goes on past the predicted touchdown (it may come late)
STROKE_DECEL_SHARE = 0.6  # of the knees' deceleration: the most a degraded touchdown's stroke asks
GLIDE_QUICKER = (1.0, 0.8, 0.64, 0.5)  # glide durations tried, shares of the longest, if it passes the reach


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


def landing_floor(spec: RobotSpec) -> float:
    """The shortest leg (m) a soft landing plans: ``LANDING_FLOOR`` of the legs from the
    stroke's shortest to the straight leg, above the shortest."""
    shortest = leg_range.shortest_leg(spec)
    return shortest + LANDING_FLOOR * (spec.max_length - shortest)


def knee_deceleration(spec: RobotSpec, weight_torque: float) -> float:
    """The body's deceleration (m/s^2) the knees' torque limit holds beyond the weight they
    carry (``weight_torque`` N·m per knee); negative if they cannot carry it."""
    return spec.gravity * (spec.actuators.knee_torque_limit / max(weight_torque, 1e-9) - 1.0)


def touchdown_at(c: LawContext, t: float, l_td: float, matching: float) -> tuple[float, float] | None:
    """(s from ``t`` to the touchdown, the leg's rate then m/s) if the leg is at ``l_td`` (m)
    when the wheels reach the ground on the CoM's measured parabola (the descending root),
    retracting so that the wheels fall at ``1 - matching`` of its speed (< 0); None if the
    wheels would not come down there. The caller checks that the estimate has a flight."""
    spec, est = c.spec, c.apex_estimate
    share, v_now = est.share(), est.com_speed(t)
    assert share is not None and v_now is not None, "path() checks the estimate"
    g, lift = spec.gravity, share * float(est.com_height(l_td) - est.com_height(est.length))
    drop = est.axle_height - spec.wheel.radius - lift  # m, the wheels' fall with the leg at l_td
    disc = v_now * v_now + 2.0 * g * drop
    if drop <= 0.0 or disc <= 0.0:
        return None
    tau = (v_now + math.sqrt(disc)) / g  # s from t
    v_td = v_now - g * tau  # m/s, the CoM's speed at touchdown (< 0)
    slope = share * est.spec_slope(l_td)  # the measured d com_height / d length there
    return tau, matching * v_td / max(slope, 1e-6)


@dataclass(frozen=True)
class DescentPlanner:
    """The leg's path from the apex to a velocity-matched touchdown (a soft landing's
    ``descent``), planned once at the apex from the CoM's measured parabola
    (:class:`~wheeljump.estimation.ApexEstimate`).

    First the plan's :class:`Glide` onto its landing length, taking ``matching`` of the fall
    speed off the wheels; if the knees cannot fly it within their torque and slew limits, the
    glide degraded continuously (less matching, a shorter leg, as far as its stroke can still
    stop the body); if no glide fits, the plan's extension, hold and matched retraction
    (:class:`Approach`); if the fall does not fit those either, the compliant extension to the
    landing length over ``extend_time``.
    """

    matching: float  # share of the fall speed the retraction takes off the wheels
    retract_time: float  # s, the glide's longest duration; an Approach's retraction time

    def path(self, c: LawContext, t: float, length: float) -> LegTrajectory:
        """The leg's reference from ``length`` (m, at rest at ``t`` s) to the touchdown."""
        plan, spec, est = c.jump_plan, c.spec, c.apex_estimate
        fallback = HeightTrajectory(length, plan.landing_length, t, c.cfg.extend_time)
        v_now = est.com_speed(t)
        if est.share() is None or v_now is None or self.matching <= 0.0:
            return fallback
        glide = self.glide(c, t, length, plan.landing_length, self.matching)
        if glide is not None:
            return glide
        # A robot whose fall is shorter than the plan's (a deeper trimmed tuck, a lower jump)
        # cannot glide the plan's way within the knees' torque and slew: it degrades along
        # one line, continuously with its state, towards the easiest safe glide: unmatched,
        # onto the shortest leg whose stroke still stops the body within STROKE_DECEL_SHARE
        # of what the knees can do (at the fall speed from the apex to the ground). The leg
        # then follows its reference, so the touchdown comes when it was predicted.
        floor = landing_floor(spec)
        height = est.axle_height - spec.wheel.radius + max(v_now, 0.0) ** 2 / (2.0 * spec.gravity)
        v_fall = math.sqrt(2.0 * spec.gravity * max(height, 0.0))  # m/s, at most
        weight_torque = abs(c.gravity_knee_torque(c.postures.at(plan.landing_length)[1])) * c.weight.ratio()
        a_max = max(knee_deceleration(spec, weight_torque), spec.gravity * 1e-3)
        stroke = v_fall * v_fall / (2.0 * STROKE_DECEL_SHARE * a_max)  # m
        l_safe = min(max(floor + stroke / STROKE_SHARE, length, floor), plan.landing_length)

        def along(x: float) -> Glide | None:
            l_td = plan.landing_length + x * (l_safe - plan.landing_length)
            return self.glide(c, t, length, l_td, (1.0 - x) * self.matching)

        best = along(1.0)
        if best is not None:
            lo, hi = 0.0, 1.0  # along(lo) does not glide, along(hi) does
            for _ in range(GLIDE_BISECTIONS):
                mid = 0.5 * (lo + hi)
                glide = along(mid)
                if glide is None:
                    lo = mid
                else:
                    hi, best = mid, glide
            return best
        return self.approach(c, t, length, fallback)

    def approach(self, c: LawContext, t: float, length: float, fallback: LegTrajectory) -> LegTrajectory:
        """When no glide fits the knees' limits (a heavy leg, a short fall): the plan's
        extension, hold and matched retraction (:class:`Approach`), as far as the fall fits
        them, else ``fallback``."""
        plan, spec, est = c.jump_plan, c.spec, c.apex_estimate
        l_td = plan.landing_length
        predicted = touchdown_at(c, t, l_td, self.matching)
        if predicted is None:
            return fallback
        tau, rate = predicted
        t_td = t + tau
        t_ext_min = MIN_EXTEND_SHARE * c.cfg.extend_time  # s
        retract = min(self.retract_time, tau - t_ext_min)  # s
        reach = c.cfg.reach_ratio * spec.max_length
        if retract < MIN_RETRACT_SHARE * self.retract_time or reach <= l_td:
            return fallback
        rate = max(rate, -2.0 * (reach - l_td) / retract)
        l_a = l_td - 0.5 * rate * retract  # the natural quintic's displacement
        t_ext = t_td - retract - t  # s, the time left for the extension
        extension = HeightTrajectory(length, l_a, t, min(c.cfg.extend_time, t_ext))
        approach = Approach(extension, l_td, rate, t_td, retract)
        # The wheels must stay off the ground until the planned touchdown.
        times = np.arange(0.0, max(tau - 2 * c.dt, 0.0), c.dt)
        lengths = np.array([approach.at(t + u)[0] for u in times])
        heights = est.wheel_heights(t, times, lengths)
        if heights is None or (heights.size and float(np.min(heights)) <= 0.0):
            return fallback
        return approach

    def glide(self, c: LawContext, t: float, length: float, l_td: float, matching: float) -> Glide | None:
        """The :class:`Glide` from ``length`` (m, at rest at ``t`` s) to a touchdown on a leg of
        ``l_td`` m that takes ``matching`` of the fall speed off the wheels, over the plan's
        ``retract_time`` (at most the time to the touchdown the controller predicts, less
        ``TOUCHDOWN_MARGIN``), quicker if it would pass the reach. None if the wheels would
        meet the ground before that touchdown, or if no such glide keeps the
        knees' inertial feed-forward within ``GLIDE_TORQUE_SHARE`` of their torque limit and
        ``GLIDE_SLEW_SHARE`` of the slew limit, its braking torque reversible by the slew limit
        before the earliest touchdown (``EARLY_TOUCHDOWN``)."""
        spec, est, cfg = c.spec, c.apex_estimate, c.cfg
        predicted = touchdown_at(c, t, l_td, matching)
        if predicted is None:
            return None
        tau, rate = predicted
        t_td = t + tau
        reach = cfg.reach_ratio * spec.max_length
        torque_cap = GLIDE_TORQUE_SHARE * spec.actuators.knee_torque_limit  # N·m
        slew_cap = GLIDE_SLEW_SHARE * (cfg.knee_torque_rate_limit or math.inf)  # N·m/s
        # The glide ends TOUCHDOWN_MARGIN before the predicted touchdown, the leg then
        # retracting at the matched rate: a ground that comes early meets a leg that no
        # longer accelerates (no inertial torque left to reverse through the slew limit).
        margin = TOUCHDOWN_MARGIN
        t_end, l_end = t_td - margin, l_td - rate * margin
        if t_end - t <= 2 * c.dt:
            return None
        times = np.arange(0.0, max(tau - 2 * c.dt, 0.0), c.dt)  # s after t, before the touchdown
        longest = min(self.retract_time, t_end - t)
        for duration in (share_ * longest for share_ in GLIDE_QUICKER):
            glide = Glide(length, l_end, rate, t_end, duration, margin + OVERRUN_TIME)
            x, _, acc = glide.profile(t + times)
            if x.size and float(np.max(x)) > reach:
                continue
            jac = np.array([kinematics.dlength_dknee(spec, kinematics.knee_angle(spec, xi)) for xi in x])
            torque = c.leg_reduced_mass * acc * jac  # N·m, the feed-forward of the step
            # The torque that brakes the extension (and retracts the leg), positive, must be
            # one the slew limit takes back to zero before the earliest touchdown: the stroke
            # after it pushes the other way.
            left = np.maximum(tau - times - EARLY_TOUCHDOWN, 0.0)  # s
            late = math.isfinite(slew_cap) and bool(np.any(torque > slew_cap * left))
            if x.size and (float(np.max(np.abs(torque))) > torque_cap or late):
                return None  # quicker glides ask more still
            if x.size > 1 and float(np.max(np.abs(np.diff(torque)))) / c.dt > slew_cap:
                return None
            heights = est.wheel_heights(t, times, x)
            if heights is None or (heights.size and float(np.min(heights)) <= 0.0):
                return None
            return glide
        return None


__all__ = [
    "Approach",
    "DescentPlanner",
    "Glide",
    "Stroke",
    "knee_deceleration",
    "landing_floor",
    "touchdown_at",
]
