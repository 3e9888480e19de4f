"""Landing laws: how the robot meets the ground and gets back to its stance. No MuJoCo here.

A landing law (:class:`~wheeljump.laws.LandingLaw`) owns the descent from the apex (the leg's
reference the flight law follows from then on, ``descent``) and takes over at touchdown
(``touchdown``, then ``step``), each step returning its six drive commands and, when it moves
it, the controller's new leg height target (a :class:`~wheeljump.commands.LawOutput`). It
reads the controller through :class:`~wheeljump.laws.LawContext` and keeps only its own state
(its stroke, its rise), reset at touchdown.

- :class:`CompliantLanding`: compliant knees for ``landing_hold_time``, then back up to the
  stance length.
- :class:`SoftLanding`: a velocity-matched touchdown (the leg glides so that the wheels meet
  the ground slowly) and a planned stop within the leg's stroke
  (:mod:`wheeljump.landing_paths`).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from wheeljump import kinematics
from wheeljump.commands import LawOutput
from wheeljump.landing_paths import Approach, Glide, Stroke
from wheeljump.postures import HeightTrajectory

if TYPE_CHECKING:
    from wheeljump.laws import LawContext, LegTrajectory
    from wheeljump.robot import RobotSpec
    from wheeljump.sensors import State


@dataclass
class CompliantLanding:
    """Compliant knees (``landing_knee_kp/kd``) for ``landing_hold_time``, then a smooth rise
    to the stance length with the stance gains; from the apex the leg extends to the
    plan's landing length over ``extend_time``."""

    def descent(self, c: LawContext, t: float, length: float) -> LegTrajectory:
        return HeightTrajectory(length, c.jump_plan.landing_length, t, c.cfg.extend_time)

    def touchdown(self, c: LawContext, s: State, length: float) -> LawOutput:
        cfg = c.cfg
        hold = HeightTrajectory(length, length, s.t, 1.0)
        height = hold.then(cfg.stance_length, s.t + cfg.landing_hold_time, cfg.squat_time)
        return LawOutput(c.stance(s, length, 0.0, cfg.landing_knee_kp, cfg.landing_knee_kd), height=height)

    def step(self, c: LawContext, s: State) -> LawOutput:
        cfg = c.cfg
        t_ref = c.reference(s.t)  # the commands act then: references and gain switch
        length, rate = c.height.at(t_ref)
        if t_ref < c.events["touchdown"] + cfg.landing_hold_time:
            return LawOutput(c.stance(s, length, rate, cfg.landing_knee_kp, cfg.landing_knee_kd))
        return LawOutput(c.stance(s, length, rate, cfg.knee_kp, cfg.knee_kd))


LANDING_FLOOR = 0.15  # of the leg stroke above min_length: the shortest leg a soft landing plans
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


def landing_floor(spec: RobotSpec) -> float:
    """The shortest leg (m) a soft landing plans: ``LANDING_FLOOR`` of the stroke above
    ``min_length``."""
    return spec.leg.min_length + LANDING_FLOOR * (spec.max_length - spec.leg.min_length)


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
    assert share is not None and v_now is not None, "descent() checks the estimate"
    g, lift = spec.gravity, share * float(est.com_height(l_td) - est.com_height(est.length))
    drop = est.axle_height - spec.wheel.radius - lift  # m, the wheels' fall with the leg at l_td
    disc = v_now * v_now + 2.0 * g * drop
    if drop <= 0.0 or disc <= 0.0:
        return None
    tau = (v_now + math.sqrt(disc)) / g  # s from t
    v_td = v_now - g * tau  # m/s, the CoM's speed at touchdown (< 0)
    slope = share * est.spec_slope(l_td)  # the measured d com_height / d length there
    return tau, matching * v_td / max(slope, 1e-6)


@dataclass
class SoftLanding:
    """A velocity-matched touchdown and a planned stop.

    From the apex the leg glides (:class:`Glide`, the least-jerk path) so that at the
    touchdown the controller predicts (the CoM's measured parabola,
    :class:`~wheeljump.estimation.ApexEstimate`) the wheels fall at only ``1 - matching``
    of the body's speed: the unsprung wheels and axles, whose impact no leg force can
    soften, meet the ground slowly. The glide keeps the knees' inertial feed-forward within
    their torque and slew limits, so the leg follows it and the touchdown comes when it was
    predicted; a robot that cannot glide the plan's way degrades continuously (less
    matching, a shorter leg, as far as its stroke can still stop the body). After
    touchdown the leg compresses along :class:`Stroke` from the measured speed, the knees
    carrying the weight plus the planned deceleration (their gravity feed-forward scaled
    by ``1 + a / g``) on a soft PD, every knee command slew-limited, the hips on the leg as
    it is; then a hold and the rise to the stance length. When no glide fits the knees'
    limits, the plan's extension, hold and matched retraction (:class:`Approach`); when
    the fall does not fit those either, the compliant descent.
    """

    matching: float = 0.5  # share of the fall speed the retraction takes off the wheels
    retract_time: float = 0.06  # s, the glide's longest duration; an Approach's retraction time
    stiffness_share: float = 0.25  # of the config's landing knee gains, around the stroke
    _stroke: Stroke | None = field(default=None, init=False, repr=False)
    _start: float = field(default=0.0, init=False, repr=False)
    _load: float = field(default=1.0, init=False, repr=False)  # measured weight / the spec's
    _t0: float = field(default=0.0, init=False, repr=False)
    _risen: bool = field(default=False, init=False, repr=False)
    _speeds: deque[float] = field(default_factory=deque, init=False, repr=False)  # m/s, body vz

    def descent(self, c: LawContext, t: float, length: float) -> LegTrajectory:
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

    def touchdown(self, c: LawContext, s: State, length: float) -> LawOutput:
        spec = c.spec
        floor = landing_floor(spec)
        length = c.leg_length(s)  # the measured leg: the stroke starts where the leg is
        distance = max(STROKE_SHARE * (length - floor), 1e-3)
        rate = c.cfg.knee_torque_rate_limit or math.inf
        # N·m per knee: the weight measured standing (the spec's scaled), not the spec's
        self._load = c.weight.ratio()
        weight_torque = abs(c.gravity_knee_torque(c.postures.at(length)[1])) * self._load
        speed = max(-s.base_vz, 0.0)
        # The knees' torque limit caps the deceleration; a leg that meets the ground already
        # short (a late touchdown) then uses more of its stroke, down to its shortest length.
        a_max = max(knee_deceleration(spec, weight_torque), 0.0)
        ramp = 0.0
        for _ in range(3):  # the ramp depends on the deceleration it ramps to
            a = min(Stroke(speed, distance, ramp).deceleration, a_max)
            ramp = 0.0 if rate == math.inf else weight_torque * (1.0 + a / spec.gravity) / rate
        if Stroke(speed, distance, ramp).deceleration > a_max > 0.0:
            needed = speed * speed / (2.0 * a_max) + 0.5 * speed * ramp  # m, the stop at a_max
            distance = min(needed, max(length - spec.leg.min_length, distance))
        self._stroke = Stroke(speed, distance, ramp)
        self._start, self._t0, self._risen = length, s.t, False
        self._speeds = deque(maxlen=max(2, round(ramp / c.dt) + 1))
        held = HeightTrajectory(length, length, s.t, 1.0)  # the height target while it stops
        out = self._step(c, s, held)
        return out if out.height is not None else replace(out, height=held)

    def stopped(self, c: LawContext, s: State) -> bool:
        """The body will have stopped falling by the time the stroke's extra force is gone,
        if it is let go now: its measured fall speed is what its measured deceleration (over
        the last ramp's time) takes off while the command is under way (``c.cut_lead``, the
        known delay and lag) and while the knees' slew limit ramps the extra torque down.

        The planned ramp down is timed for the spec's masses and drives: a lighter robot, or
        drives quicker than the spec's, stops before it, and the rest of the planned force
        throws the body up, the legs' damping then pulling the wheels off the ground.
        """
        stroke = self._stroke
        assert stroke is not None, "touchdown() plans the stroke"
        speeds = self._speeds
        speeds.append(s.base_vz)
        u = c.reference(s.t) - self._t0
        fall = -s.base_vz  # m/s
        if u < stroke.ramp or len(speeds) < 2:
            return False
        decel = (speeds[-1] - speeds[0]) / ((len(speeds) - 1) * c.dt)  # m/s^2
        if decel <= 0.0:
            return fall <= 0.0
        rate = c.cfg.knee_torque_rate_limit
        extra = (
            abs(c.gravity_knee_torque(0.5 * (s.q_knee[0] + s.q_knee[1])))
            * self._load
            * stroke.at(u)[2]
            / c.spec.gravity
        )
        release = 0.0 if rate is None else extra / rate  # s, the extra torque ramped down
        return fall <= decel * (0.5 * release + c.cut_lead)

    def step(self, c: LawContext, s: State) -> LawOutput:
        return self._step(c, s, c.height)

    def _step(self, c: LawContext, s: State, height: HeightTrajectory) -> LawOutput:
        """The stroke, then the rise (the new height target) from the leg as it is; ``height``
        is the controller's height target."""
        cfg, stroke = c.cfg, self._stroke
        assert stroke is not None, "touchdown() plans the stroke"
        t_ref = c.reference(s.t)
        u = t_ref - self._t0
        rate_limit = cfg.knee_torque_rate_limit or math.inf
        kp, kd = self.stiffness_share * cfg.landing_knee_kp, self.stiffness_share * cfg.landing_knee_kd
        if u < stroke.duration and not (self._risen or self.stopped(c, s)):
            down, speed, a = stroke.at(u)
            length = self._start - down
            qk = c.postures.at(length)[1]
            # The weight and the deceleration of the measured load, on top of the spec's weight
            offset = c.gravity_knee_torque(qk) * (self._load * (1.0 + a / c.spec.gravity) - 1.0)
            # The hips hold the posture of the leg as it is: the soft knees let it lag the
            # plan, and the rise starts from it (no step of the hips' reference then).
            return LawOutput(c.stance(s, length, -speed, kp, kd, offset, rate_limit, measured_posture=True))
        rise = None
        if not self._risen:
            self._risen = True
            end = c.leg_length(s)
            rate = max(c.leg_rate(s), 0.0)
            hold = cfg.landing_hold_time
            held = HeightTrajectory(end, end + 0.5 * rate * hold, t_ref, hold, rate)
            height = rise = held.then(cfg.stance_length, t_ref + hold, cfg.squat_time)
        length, rate = height.at(t_ref)
        return LawOutput(c.stance(s, length, rate, cfg.knee_kp, cfg.knee_kd, 0.0, rate_limit), height=rise)


__all__ = [
    "CompliantLanding",
    "SoftLanding",
    "knee_deceleration",
    "landing_floor",
    "touchdown_at",
]
