"""Flight and landing laws: the strategies a jump plan picks for those phases. No MuJoCo here.

A :class:`~wheeljump.controller.JumpPlan` names one flight law and one landing
law; the :class:`~wheeljump.controller.Controller` calls them with itself as
the context (its config, posture table, joint PD and feed-forward helpers).
A law keeps the state of one jump (its leg length reference, whether the apex
was seen) and resets it when its phase starts, as a push profile does.

Flight laws decide when the push-off ends (:meth:`FlightLaw.liftoff`), set up
the flight's leg reference (:meth:`FlightLaw.start`) and give the hip and knee
drive commands of each flight step (:meth:`FlightLaw.step`; references read at
``c.reference(s.t)``, when the commands act after the drives' delay):

A clean take-off: once both wheels have left the ground they must not touch it
again before the landing (``metrics.JumpMetrics.recontacts``). So both laws end
the push as soon as both wheels' measured forces fall below ``liftoff_force``
(:func:`airborne`; a push still extending the leg then would drive the wheels
back into the ground), and both start the flight's hip reference from the
hips' measured angle and speed (:class:`HipBlend`): the push holds the legs
vertical in the world, the flight posture is relative to the body, and a step of
the body's pitch into the hip reference would saturate the hips and swing the
wheels down.

- :class:`StiffTuckFlight`, for the baselines (the W-JBD spring, the velocity
  cut): flight starts when the wheels leave the ground, or the leg is nearly
  straight (or stops extending); stiff knee PD on a quintic tuck from the
  measured extension rate, then the extension to the landing length from the
  apex (torque steps on purpose).
- :class:`SmoothTuckFlight`, for BOTP plans: flight starts at the first step
  after the profile's release ramp ends, its references (leg length, hips) taken
  from the measured state extrapolated back to the ramp's end, a time
  interpolated within the control step, so the jump is a continuous function of
  the plan; or when the wheels leave before the ramp ends. The leg follows a
  :class:`kinematics.Tuck` (brake the extension within the reach, which also
  lifts the wheels if they are still down, then a minimum-jerk tuck), tracked
  by an inertial feed-forward (the reduced mass of the wheel, axle and calf
  against the rest, times the reference acceleration) plus a soft PD. Its knee
  commands, from push start to touchdown, are slew-limited to the config's
  ``knee_torque_rate_limit``. The tuck closes the loop on the outcome
  (:meth:`SmoothTuckFlight.trimmed_tuck`): at the brake's end it predicts the
  wheels' apex from the CoM's measured flight (:class:`~wheeljump.estimation.ApexEstimate`)
  and, for a plan that knows the apex it reaches on the nominal robot
  (``JumpPlan.flight_apex``), tucks so much deeper or shallower that the apex is
  that one: a robot that left a little faster or slower than the plan (heavier
  wheels, a longer drive delay, a torque lag) still clears the planned height.
  It trims again every ``RETRIM_PERIOD`` until ``RETRIM_STOP`` before the tuck's end,
  for a plan that knows how the nominal robot's own prediction moved in its tuck
  (``JumpPlan.apex_drift``): the prediction made early in the flight leans on the
  spec's masses for the lift the tuck gives, and one made later sees more of this
  robot's own flight. Each re-trim puts this robot's prediction where the nominal
  robot's was at the same time after lift-off, so what the prediction gets wrong on
  both alike cancels (a robot whose body or legs are 15-20 % heavier or lighter: within
  0.4 % of the nominal jump, against 1.3-1.8 % with one trim; ``tests/test_jump.py``).
  The predictions take the leg to follow the tuck's reference, off it by the plan's
  ``tracking_carry`` share of its tracking error when the trim is made, grown from none
  at the brake's end to all at the last re-trim (:func:`carry_weight`; robust BOTP tunes
  the share, 0 otherwise): a joint with more friction lags its reference and stays behind
  it (carried whole, its error falls from -0.8 % to -0.08 %), more knee damping lags
  while the leg moves fast (-1.1 % to +0.2 %).

The landing law owns the descent from the apex and takes over at touchdown:
:class:`SoftLanding` matches the wheels' fall and plans the stop (below);
:class:`CompliantLanding`: compliant
knees for ``landing_hold_time``, then back up to the stance length.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, ClassVar, Protocol

import numpy as np

from wheeljump import kinematics
from wheeljump.drive import DriveCommand, new_command
from wheeljump.postures import HeightTrajectory

if TYPE_CHECKING:
    from wheeljump.controller import Controller, State
    from wheeljump.robot import RobotSpec

# A control step's six drive commands (ordered like controller.ACTUATORS)
Commands = tuple[DriveCommand, DriveCommand, DriveCommand, DriveCommand, DriveCommand, DriveCommand]

RETRIM_PERIOD = 0.01  # s between the flight's re-trims (the first one at the brake's end)
RETRIM_STOP = 0.03  # s before the tuck's end: no re-trim later (the tuck is nearly done)
TRIM_DEADBAND = 1e-9  # m: a re-trim whose prediction is this close to its target moves nothing
TRIM_TOP = 0.6  # of the leg stroke above min_length: the longest trimmed tuck (the longest searched)


@dataclass(frozen=True)
class HipBlend:
    """The flight's hip reference offset: from the hips' measured angle and speed at lift-off
    (relative to the squat posture's) to zero, by a quintic over ``duration`` s from ``t0`` s.

    The push holds the hip->axle line vertical in the world, the flight's posture is
    relative to the body: without the blend, the body's pitch (and pitch rate) at lift-off
    would be a step of the hip reference, a saturated hip torque that swings the wheels
    back down into the ground.
    """

    offsets: tuple[float, float]  # rad, measured - posture hip angle at t0 (left, right)
    rates: tuple[float, float]  # rad/s, measured - posture hip speed at t0
    t0: float  # s
    duration: float  # s

    def at(self, t: float) -> tuple[tuple[float, float], tuple[float, float]]:
        """((left, right) offsets rad, (left, right) offset rates rad/s) at ``t`` s."""
        if self.duration <= 0.0:
            return (0.0, 0.0), (0.0, 0.0)
        u = t - self.t0
        o0, r0 = kinematics.quintic(self.offsets[0], self.rates[0], 0.0, self.duration, u)
        o1, r1 = kinematics.quintic(self.offsets[1], self.rates[1], 0.0, self.duration, u)
        return (o0, o1), (r0, r1)


NO_BLEND = HipBlend((0.0, 0.0), (0.0, 0.0), 0.0, 0.0)


def hip_blend(c: Controller, s: State, length: float, rate: float, t0: float, duration: float) -> HipBlend:
    """The :class:`HipBlend` from the measured hips at leg length ``length`` (m) extending at
    ``rate`` (m/s), extrapolated back to the lift-off time ``t0`` (s, at or before ``s.t``)."""
    qh, _, dh, _ = c.postures.at(length)
    back = s.t - t0
    r0, r1 = s.dq_hip[0] - dh * rate, s.dq_hip[1] - dh * rate
    return HipBlend((s.q_hip[0] - qh - r0 * back, s.q_hip[1] - qh - r1 * back), (r0, r1), t0, duration)


def flight_knee_offset(c: Controller, length: float, acc: float) -> float:
    """The knees' ``knee_offset`` (N·m) in flight on the posture at ``length`` (m) moving with
    acceleration ``acc`` (m/s^2): no weight on the legs (the gravity feed-forward taken off
    again), the leg's inertial torque (its reduced mass times ``acc``) added."""
    qk = c.postures.at(length)[1]
    return c.leg_reduced_mass * acc * kinematics.dlength_dknee(c.spec, qk) - c.gravity_knee_torque(qk)


def blended_hips(c: Controller, length: float, rate: float, blend: HipBlend, t: float) -> list[DriveCommand]:
    """Hip commands on the posture at ``length`` (m, moving at ``rate`` m/s) plus ``blend``
    at ``t`` (s); the config's hip gains."""
    qh, _, dh, _ = c.postures.at(length)
    (o0, o1), (r0, r1) = blend.at(t)
    kp, kd = c.cfg.hip_kp, c.cfg.hip_kd
    return [
        new_command((qh + o0, dh * rate + r0, 0.0, kp, kd, math.inf, 0.0)),
        new_command((qh + o1, dh * rate + r1, 0.0, kp, kd, math.inf, 0.0)),
    ]


def airborne(c: Controller, s: State) -> bool:
    """Both wheels' measured normal forces below the config's ``liftoff_force``."""
    f = c.cfg.liftoff_force
    return s.wheel_force[0] < f and s.wheel_force[1] < f


class FlightLaw(Protocol):
    """How the legs move between lift-off and touchdown."""

    slew_limited: ClassVar[bool]  # push and flight knee commands slew-limited
    apex_seen: bool  # the apex passed: touchdown may be detected from now on

    def liftoff(
        self, c: Controller, s: State, t: float, length: float, rate: float, released: bool
    ) -> float | None:
        """The lift-off time (s) if the push ends in this step, else None.

        ``t`` is the time since push start (s), ``length`` the leg length (m), ``rate``
        its extension rate (m/s), ``released`` whether the push torque has reached zero.
        """

    def start(self, c: Controller, s: State, length: float, rate: float, t0: float) -> None:
        """Begin the flight at lift-off time ``t0`` (s, at or before ``s.t``)."""

    def step(self, c: Controller, s: State) -> tuple[list[DriveCommand], list[DriveCommand], float]:
        """(hip commands, knee commands, reference leg length m); references are read at
        ``c.reference(s.t)``, when the commands will act."""


class LegTrajectory(Protocol):
    """A leg length reference in time (:class:`~wheeljump.postures.HeightTrajectory`)."""

    def at(self, t: float) -> tuple[float, float]:
        """(length m, rate m/s) at ``t`` (s)."""

    def accel(self, t: float) -> float:
        """Length acceleration (m/s^2) at ``t`` (s)."""


class LandingLaw(Protocol):
    """How the robot meets the ground and gets back to its stance."""

    def descent(self, c: Controller, t: float, length: float) -> LegTrajectory:
        """The leg's reference from the apex, at ``t`` (s) and length ``length`` (m), to the
        touchdown."""

    def touchdown(self, c: Controller, s: State, length: float) -> Commands:
        """Commands of the touchdown step; ``length`` (m) is the leg reference at touchdown."""

    def step(self, c: Controller, s: State) -> Commands:
        """Commands of a step after touchdown."""


@dataclass
class StiffTuckFlight:
    """Baseline flight: a quintic tuck from the lift-off extension rate, stiff knee PD."""

    slew_limited: ClassVar[bool] = False
    apex_seen: bool = field(default=False, init=False)
    _ref: LegTrajectory | None = field(default=None, init=False, repr=False)
    _hips: HipBlend = field(default=NO_BLEND, init=False, repr=False)
    _descending: bool = field(default=False, init=False, repr=False)

    def liftoff(
        self, c: Controller, s: State, t: float, length: float, rate: float, released: bool
    ) -> float | None:
        if length >= c.reach or (released and rate <= 0.0) or airborne(c, s):
            return s.t
        return None

    def start(self, c: Controller, s: State, length: float, rate: float, t0: float) -> None:
        plan = c.jump_plan
        self._ref = HeightTrajectory(length, plan.tuck_length, s.t, c.tuck_time, max(rate, 0.0))
        self._hips = hip_blend(c, s, length, rate, s.t, c.tuck_time)
        self.apex_seen = False
        self._descending = False

    def step(self, c: Controller, s: State) -> tuple[list[DriveCommand], list[DriveCommand], float]:
        plan, cfg, ref = c.jump_plan, c.cfg, self._ref
        assert ref is not None, "start() sets the reference"
        in_flight = s.t - c.events["liftoff"]
        t_ref = c.reference(s.t)
        if not self.apex_seen and s.base_vz <= 0.0 and in_flight >= c.tuck_time:
            self.apex_seen = True
            c.events["apex"] = s.t
        if self.apex_seen and not self._descending and s.t >= c.events["apex"] + plan.descent_delay:
            self._descending = True
            tuck_now, _ = ref.at(t_ref)
            ref = self._ref = plan.landing.descent(c, t_ref, tuck_now)
        length, rate = ref.at(t_ref)
        # The inertial feed-forward keeps a heavy leg on its tuck (no overshoot the model
        # leaves out).
        ff = flight_knee_offset(c, length, ref.accel(t_ref))
        _, knees = c.joint_commands(length, rate, cfg.knee_kp, cfg.knee_kd, knee_offset=ff)
        return blended_hips(c, length, rate, self._hips, t_ref), knees, length


@dataclass
class SmoothTuckFlight:
    """BOTP flight: brake and tuck (:class:`kinematics.Tuck`), inertial feed-forward, soft PD."""

    slew_limited: ClassVar[bool] = True
    apex_seen: bool = field(default=False, init=False)
    _tuck: kinematics.Tuck | None = field(default=None, init=False, repr=False)
    _extend: LegTrajectory | None = field(default=None, init=False, repr=False)
    _hips: HipBlend = field(default=NO_BLEND, init=False, repr=False)
    _trim_pending: bool = field(default=False, init=False, repr=False)
    _next_trim: float = field(default=math.inf, init=False, repr=False)  # s, the next re-trim

    def liftoff(
        self, c: Controller, s: State, t: float, length: float, rate: float, released: bool
    ) -> float | None:
        end = c.jump_plan.profile.release_end()
        if end is not None and t >= end:  # the release ramp ended within the last step
            return c.push_start + end
        if end is not None and airborne(c, s):  # the wheels left before the ramp ended
            return s.t
        if length >= c.reach or (released and rate <= 0.0 and end is None):  # the reach first
            return s.t
        return None

    def start(self, c: Controller, s: State, length: float, rate: float, t0: float) -> None:
        """The reference starts from the measured length and rate, extrapolated back to ``t0``."""
        cfg = c.cfg
        self.apex_seen = False
        self._extend = None
        start = length - max(rate, 0.0) * (s.t - t0)
        self._tuck = kinematics.Tuck(
            start,
            rate,
            c.jump_plan.tuck_length,
            c.tuck_time,
            cfg.reach_ratio * c.spec.max_length,
            cfg.brake_time,
            t0,
        )
        self._hips = hip_blend(c, s, length, rate, t0, c.tuck_time)
        self._trim_pending = True

    def step(self, c: Controller, s: State) -> tuple[list[DriveCommand], list[DriveCommand], float]:
        plan, cfg, tuck = c.jump_plan, c.cfg, self._tuck
        assert tuck is not None, "start() sets the tuck"
        t_ref = c.reference(s.t)
        if self._trim_pending:
            tuck = self._trim(c, s, t_ref, tuck)
        elif self._extend is None and not self.apex_seen and s.t >= self._next_trim:
            tuck = self._retrim(c, s, tuck)
        if not self.apex_seen and s.base_vz <= 0.0 and s.t >= tuck.end_time:
            self.apex_seen = True
            c.events["apex"] = s.t
        if self.apex_seen and self._extend is None and s.t >= c.events["apex"] + plan.descent_delay:
            self._extend = plan.landing.descent(c, t_ref, tuck.end)
        if self._extend is None:
            length, rate, acc = tuck.at(t_ref)
        else:
            length, rate = self._extend.at(t_ref)
            acc = self._extend.accel(t_ref)
        # The inertial feed-forward makes the leg follow the reference without stiff gains.
        ff = flight_knee_offset(c, length, acc)
        kp, kd = cfg.smooth_flight_knee_kp, cfg.smooth_flight_knee_kd
        _, knees = c.joint_commands(length, rate, kp, kd, knee_offset=ff)
        return blended_hips(c, length, rate, self._hips, t_ref), knees, length

    def _trim(self, c: Controller, s: State, t_ref: float, tuck: kinematics.Tuck) -> kinematics.Tuck:
        """At the brake's end, set the tuck's length from the controller's apex estimate."""
        if t_ref < tuck.t0 + tuck.brake[1]:
            return tuck  # still braking: the tuck has not started
        self._trim_pending = False
        self._next_trim = s.t + RETRIM_PERIOD
        carry = self._carry(c, s, tuck)
        predicted = c.apex_estimate.wheel_apex(s.t, _carried(tuck, carry))
        c.predicted_apex = predicted
        return self._tucked_to(tuck, self.trimmed_tuck(c, tuck, s.t, predicted, carry=carry))

    @staticmethod
    def _carry(c: Controller, s: State, tuck: kinematics.Tuck) -> float:
        """The leg's tracking error (m, measured length less the tuck's reference now) the
        plan expects still there at the apex: its ``tracking_carry`` share, grown over the
        re-trims' window (:func:`carry_weight`)."""
        share = c.jump_plan.tracking_carry
        if share == 0.0:
            return 0.0
        error = c.apex_estimate.length - float(tuck.tuck_lengths(np.array([s.t]))[0])
        return share * carry_weight(tuck, s.t) * error

    def _tucked_to(self, tuck: kinematics.Tuck, end: float) -> kinematics.Tuck:
        """``tuck`` with its length ``end`` (m), kept as the flight's tuck."""
        if end != tuck.end:
            tuck = self._tuck = replace(tuck, end=end)
        return tuck

    def _retrim(self, c: Controller, s: State, tuck: kinematics.Tuck) -> kinematics.Tuck:
        """A later trim: a plan without a nominal apex records its prediction now
        (``Controller.apex_track``); one with ``apex_drift`` re-solves the tuck's length for
        the nominal robot's prediction at this time after lift-off."""
        self._next_trim = s.t + RETRIM_PERIOD
        if s.t >= tuck.end_time - RETRIM_STOP:
            return tuck
        plan = c.jump_plan
        after = s.t - c.events["liftoff"]  # s
        carry = self._carry(c, s, tuck)
        predicted = c.apex_estimate.wheel_apex(s.t, _carried(tuck, carry))
        if predicted is None:
            return tuck
        if plan.flight_apex is None:
            c.apex_track.append((after, predicted))
            return tuck
        if not plan.apex_drift:
            return tuck
        times, drifts = zip(*plan.apex_drift, strict=True)
        if not times[0] <= after <= times[-1]:
            return tuck
        goal = plan.flight_apex + float(np.interp(after, times, drifts))
        if abs(predicted - goal) <= TRIM_DEADBAND:
            return tuck
        return self._tucked_to(tuck, self.trimmed_tuck(c, tuck, s.t, predicted, goal, carry))

    @staticmethod
    def trimmed_tuck(
        c: Controller,
        tuck: kinematics.Tuck,
        t: float,
        predicted: float | None,
        goal: float | None = None,
        carry: float = 0.0,
    ) -> float:
        """The tuck length (m) that puts the wheels' apex, predicted at ``t`` (s), at ``goal``
        (m; by default where the plan's nominal jump puts it, ``plan.flight_apex``;
        ``predicted`` is the apex of ``tuck``), within the leg's shortest length and
        ``TRIM_TOP`` of its stroke (bisection: a longer tuck lowers the wheels); the leg
        expected ``carry`` m off its reference (:meth:`_carry`)."""
        plan, spec = c.jump_plan, c.spec
        if goal is None:
            goal = plan.flight_apex
        if goal is None or predicted is None or predicted == goal:
            return plan.tuck_length
        lo = min(plan.tuck_length, spec.leg.min_length)
        hi = max(plan.tuck_length, spec.leg.min_length + TRIM_TOP * (spec.max_length - spec.leg.min_length))

        def apex(end: float) -> float:
            value = c.apex_estimate.wheel_apex(t, _carried(replace(tuck, end=end), carry))
            assert value is not None, "the estimate has an airborne step"
            return value

        if apex(lo) <= goal:
            return lo
        if apex(hi) >= goal:
            return hi
        for _ in range(30):  # 0.3 m / 2^30: far below a micrometre
            mid = 0.5 * (lo + hi)
            if apex(mid) > goal:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)


def carry_weight(tuck: kinematics.Tuck, t: float) -> float:
    """How much of the leg's tracking error at ``t`` (s) a trim carries to the apex, from 0
    at the brake's end to 1 at ``RETRIM_STOP`` before the tuck's end, linear in time.

    Early in the flight the error is mostly what will not last: the brake's lag (the
    leg still extending, so a joint's friction pulls it the other way than in the tuck)
    and the tuck's acceleration on legs heavier or lighter than the spec's. Later it is
    mostly what stays, a joint's friction. Measured on BOTP's 0.2 m answer, 150 robots
    with 2 ms drives and carry 1: p95 |height error| 1.21 % carried whole at every trim,
    1.13 % grown; the damping and friction alone 0.61 % -> 0.16 %."""
    _, t_brake = tuck.brake
    window = tuck.duration - RETRIM_STOP
    if window <= 0.0:
        return 1.0
    return float(np.clip((t - tuck.t0 - t_brake) / window, 0.0, 1.0))


def _carried(tuck: kinematics.Tuck, carry: float) -> Callable[[np.ndarray], np.ndarray]:
    """The leg lengths (times s -> m) ``tuck`` gives, ``carry`` m off its reference."""
    if carry == 0.0:
        return tuck.tuck_lengths
    return lambda times: tuck.tuck_lengths(times) + carry


@dataclass
class CompliantLanding:
    """Compliant knees (``landing_knee_kp/kd``) for ``landing_hold_time``, then a smooth rise
    to the stance length with the stance gains; from the apex the leg extends to the
    plan's landing length over ``extend_time``."""

    def descent(self, c: Controller, t: float, length: float) -> LegTrajectory:
        return HeightTrajectory(length, c.jump_plan.landing_length, t, c.cfg.extend_time)

    def touchdown(self, c: Controller, s: State, length: float) -> Commands:
        cfg = c.cfg
        c.height = HeightTrajectory(length, length, s.t, 1.0)
        c.set_height(cfg.stance_length, s.t + cfg.landing_hold_time)
        return c.stance(s, length, 0.0, cfg.landing_knee_kp, cfg.landing_knee_kd)

    def step(self, c: Controller, s: State) -> Commands:
        cfg = c.cfg
        t_ref = c.reference(s.t)  # the commands act then: references and gain switch
        length, rate = c.height.at(t_ref)
        if t_ref < c.events["touchdown"] + cfg.landing_hold_time:
            return c.stance(s, length, rate, cfg.landing_knee_kp, cfg.landing_knee_kd)
        return c.stance(s, length, rate, cfg.knee_kp, cfg.knee_kd)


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


def landing_floor(spec: RobotSpec) -> float:
    """The shortest leg (m) a soft landing plans: ``LANDING_FLOOR`` of the stroke above
    ``min_length``."""
    return spec.leg.min_length + LANDING_FLOOR * (spec.max_length - spec.leg.min_length)


def knee_deceleration(spec: RobotSpec, weight_torque: float) -> float:
    """The body's deceleration (m/s^2) the knees' torque limit holds beyond the weight they
    carry (``weight_torque`` N·m per knee); negative if they cannot carry it."""
    return spec.gravity * (spec.actuators.knee_torque_limit / max(weight_torque, 1e-9) - 1.0)


def touchdown_at(c: Controller, t: float, l_td: float, matching: float) -> tuple[float, float] | None:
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

    def descent(self, c: Controller, t: float, length: float) -> LegTrajectory:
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

    def approach(self, c: Controller, t: float, length: float, fallback: LegTrajectory) -> LegTrajectory:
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

    def glide(self, c: Controller, t: float, length: float, l_td: float, matching: float) -> Glide | None:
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

    def touchdown(self, c: Controller, s: State, length: float) -> Commands:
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
        c.height = HeightTrajectory(length, length, s.t, 1.0)
        return self.step(c, s)

    def stopped(self, c: Controller, s: State) -> bool:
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

    def step(self, c: Controller, s: State) -> Commands:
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
            return c.stance(s, length, -speed, kp, kd, offset, rate_limit, measured_posture=True)
        if not self._risen:
            self._risen = True
            end = c.leg_length(s)
            rate = max(c.leg_rate(s), 0.0)
            hold = cfg.landing_hold_time
            c.height = HeightTrajectory(end, end + 0.5 * rate * hold, t_ref, hold, rate)
            c.set_height(cfg.stance_length, t_ref + hold)
        length, rate = c.height.at(t_ref)
        return c.stance(s, length, rate, cfg.knee_kp, cfg.knee_kd, 0.0, rate_limit)
