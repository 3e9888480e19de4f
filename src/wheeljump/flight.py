"""Flight laws: how the legs move between lift-off and touchdown. No MuJoCo here.

A flight law (:class:`~wheeljump.laws.FlightLaw`) decides when the push-off ends
(``liftoff``), sets up the flight's leg reference (``start``) and gives each flight step's
six drive commands and what it observed (``step``, a :class:`~wheeljump.commands.LawOutput`:
the apex event, the wheels' apex it predicts; references read at ``c.reference(s.t)``, when
the commands act after the drives' delay). It reads the controller through
:class:`~wheeljump.laws.LawContext` and keeps only its own state (its tuck, its trims),
reset by ``start``.

A clean take-off: once both wheels have left the ground they must not touch it
again before the landing (``metrics.JumpMetrics.recontacts``). So both laws end
the push as soon as the wheels have left the ground (a push still extending the
leg then would drive the wheels back into the ground), and both start the flight's
hip reference from the hips' measured angle and speed (:class:`HipBlend`): the
push holds the legs vertical in the world, the flight posture is relative to the
body, and a step of the body's pitch into the hip reference would saturate the
hips and swing the wheels down.

The wheels have left the ground (:class:`TakeOff`) when both estimated ground forces
(:class:`~wheeljump.state_estimation.StateEstimator`) have been below the lift-off
threshold (:class:`~wheeljump.contact.ContactThresholds`) since an instant after a wheel was on the ground in
the push (off it at the push start, they hop), the body rising and the leg longer than at
the push start: the lift-off is that instant, called in the step it is seen, confirmed by
the controller (:mod:`controller`).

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
  (:func:`brake_end_trim`, :func:`trimmed_tuck`): at the brake's end it predicts the wheels'
  apex from the CoM's measured flight (:class:`~wheeljump.estimation.ApexEstimate`)
  and, for a plan that knows the apex it reaches on the nominal robot
  (``JumpPlan.flight_apex``), tucks so much deeper or shallower that the apex is
  that one: a robot that left a little faster or slower than the plan (heavier
  wheels, a longer drive delay, a torque lag) still clears the planned height.
  It trims again (:func:`retrim`) every ``RETRIM_PERIOD`` until ``RETRIM_STOP`` before the
  tuck's end, for a plan that knows how the nominal robot's own prediction moved in its tuck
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
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from wheeljump import kinematics, leg_range
from wheeljump.commands import LawOutput, pack_commands, slewed
from wheeljump.contact import ContactSpells
from wheeljump.drive import DriveCommand, new_command
from wheeljump.postures import HeightTrajectory

if TYPE_CHECKING:
    from wheeljump.laws import LawContext, LegTrajectory
    from wheeljump.sensors import State

RETRIM_PERIOD = 0.01  # s between the flight's re-trims (the first one at the brake's end)
RETRIM_STOP = 0.03  # s before the tuck's end: no re-trim later (the tuck is nearly done)
TRIM_DEADBAND = 1e-9  # m: a re-trim whose prediction is this close to its target moves nothing
TRIM_TOP = 0.6  # of the legs above the stroke's shortest: the longest trimmed tuck (the longest searched)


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


@dataclass
class TakeOff:
    """A push's lift-off (the module's text): :meth:`time` every push step, ``t = 0`` anew."""

    contact: ContactSpells = field(default_factory=ContactSpells)  # since the push start
    start_length: float = 0.0  # m, the leg at the push start

    def time(self, c: LawContext, s: State, t: float) -> float | None:
        """The lift-off's time (s, the wheels' spell's first instant) if it is called at ``s``,
        ``t`` s after the push start; else None."""
        if t <= 0.0:
            self.contact, self.start_length = ContactSpells(), c.leg_length(s)
        self.contact.update(s.t - c.estimate.force_age, c.estimate.wheel_force, c.thresholds)
        since = self.contact.off_since
        if since is None or c.estimate.body_vz <= 0.0 or c.leg_length(s) <= self.start_length:
            return None  # on the ground, or the body not thrown up by the leg: no take-off
        return since


def hip_blend(c: LawContext, s: State, length: float, rate: float, t0: float, duration: float) -> HipBlend:
    """The :class:`HipBlend` from the measured hips at leg length ``length`` (m) extending at
    ``rate`` (m/s), extrapolated back to the lift-off time ``t0`` (s, at or before ``s.t``)."""
    qh, _, dh, _ = c.postures.at(length)
    back = s.t - t0
    r0, r1 = s.dq_hip[0] - dh * rate, s.dq_hip[1] - dh * rate
    return HipBlend((s.q_hip[0] - qh - r0 * back, s.q_hip[1] - qh - r1 * back), (r0, r1), t0, duration)


def flight_knee_offset(c: LawContext, length: float, acc: float) -> float:
    """The knees' ``knee_offset`` (N·m) in flight on the posture at ``length`` (m) moving with
    acceleration ``acc`` (m/s^2): no weight on the legs (the gravity feed-forward taken off
    again), the leg's inertial torque (its reduced mass times ``acc``) added."""
    qk = c.postures.at(length)[1]
    return c.leg_reduced_mass * acc * kinematics.dlength_dknee(c.spec, qk) - c.gravity_knee_torque(qk)


def blended_hips(c: LawContext, length: float, rate: float, blend: HipBlend, t: float) -> list[DriveCommand]:
    """Hip commands on the posture at ``length`` (m, moving at ``rate`` m/s) plus ``blend``
    at ``t`` (s); the config's hip gains."""
    qh, _, dh, _ = c.postures.at(length)
    (o0, o1), (r0, r1) = blend.at(t)
    kp, kd = c.cfg.hip_kp, c.cfg.hip_kd
    return [
        new_command((qh + o0, dh * rate + r0, 0.0, kp, kd, math.inf, 0.0)),
        new_command((qh + o1, dh * rate + r1, 0.0, kp, kd, math.inf, 0.0)),
    ]


@dataclass
class StiffTuckFlight:
    """Baseline flight: a quintic tuck from the lift-off extension rate, stiff knee PD."""

    slew_limited: ClassVar[bool] = False
    _ref: LegTrajectory | None = field(default=None, init=False, repr=False)
    _hips: HipBlend = field(default=NO_BLEND, init=False, repr=False)
    _apex: float | None = field(default=None, init=False, repr=False)  # s, when the apex passed
    _descending: bool = field(default=False, init=False, repr=False)
    _takeoff: TakeOff = field(default_factory=TakeOff, init=False, repr=False)

    def liftoff(
        self, c: LawContext, s: State, t: float, length: float, rate: float, released: bool
    ) -> float | None:
        left = self._takeoff.time(c, s, t)  # every push step: the record of the wheels' forces
        if length >= c.reach or (released and rate <= 0.0):
            return s.t
        return left

    def start(self, c: LawContext, s: State, length: float, rate: float, t0: float) -> None:
        plan = c.jump_plan
        self._ref = HeightTrajectory(length, plan.tuck_length, s.t, c.tuck_time, max(rate, 0.0))
        self._hips = hip_blend(c, s, length, rate, s.t, c.tuck_time)
        self._apex = None
        self._descending = False

    def step(self, c: LawContext, s: State) -> LawOutput:
        plan, cfg, ref = c.jump_plan, c.cfg, self._ref
        assert ref is not None, "start() sets the reference"
        in_flight = s.t - c.events["liftoff"]
        t_ref = c.reference(s.t)
        events: tuple[tuple[str, float], ...] = ()
        if self._apex is None and c.estimate.body_vz <= 0.0 and in_flight >= c.tuck_time:
            self._apex = s.t
            events = (("apex", s.t),)
        if self._apex is not None and not self._descending and s.t >= self._apex + plan.descent_delay:
            self._descending = True
            tuck_now, _ = ref.at(t_ref)
            ref = self._ref = plan.landing.descent(c, t_ref, tuck_now)
        length, rate = ref.at(t_ref)
        # The inertial feed-forward keeps a heavy leg on its tuck (no overshoot the model
        # leaves out).
        ff = flight_knee_offset(c, length, ref.accel(t_ref))
        _, knees = c.joint_commands(length, rate, cfg.knee_kp, cfg.knee_kd, knee_offset=ff)
        hips = blended_hips(c, length, rate, self._hips, t_ref)
        return LawOutput(pack_commands(hips, knees, c.wheels.spin(s)), events, leg_length=length)


@dataclass
class SmoothTuckFlight:
    """BOTP flight: brake and tuck (:class:`kinematics.Tuck`, trimmed by :func:`brake_end_trim`
    and :func:`retrim`), inertial feed-forward, soft PD."""

    slew_limited: ClassVar[bool] = True
    _tuck: kinematics.Tuck | None = field(default=None, init=False, repr=False)
    _extend: LegTrajectory | None = field(default=None, init=False, repr=False)
    _hips: HipBlend = field(default=NO_BLEND, init=False, repr=False)
    _apex: float | None = field(default=None, init=False, repr=False)  # s, when the apex passed
    _trim_pending: bool = field(default=False, init=False, repr=False)
    _next_trim: float = field(default=math.inf, init=False, repr=False)  # s, the next re-trim
    _takeoff: TakeOff = field(default_factory=TakeOff, init=False, repr=False)

    def liftoff(
        self, c: LawContext, s: State, t: float, length: float, rate: float, released: bool
    ) -> float | None:
        left = self._takeoff.time(c, s, t)  # every push step: the record of the wheels' forces
        end = c.jump_plan.profile.release_end()
        if end is not None and t >= end:  # the release ramp ended within the last step
            return c.push_start + end
        if end is not None and left is not None:  # the wheels left before the ramp ended
            return left
        if length >= c.reach or (released and rate <= 0.0 and end is None):  # the reach first
            return s.t
        return None

    def start(self, c: LawContext, s: State, length: float, rate: float, t0: float) -> None:
        """The reference starts from the measured length and rate, extrapolated back to ``t0``."""
        cfg = c.cfg
        self._apex = None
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

    def step(self, c: LawContext, s: State) -> LawOutput:
        plan, cfg, tuck = c.jump_plan, c.cfg, self._tuck
        assert tuck is not None, "start() sets the tuck"
        t_ref = c.reference(s.t)
        predicted: float | None = None
        track: tuple[float, float] | None = None
        end: float | None = None  # m, a trimmed tuck's length
        if self._trim_pending:
            if t_ref >= tuck.t0 + tuck.brake[1]:  # the brake has ended: the tuck starts
                self._trim_pending = False
                self._next_trim = s.t + RETRIM_PERIOD
                end, predicted = brake_end_trim(c, tuck, s.t)
        elif self._extend is None and self._apex is None and s.t >= self._next_trim:
            self._next_trim = s.t + RETRIM_PERIOD
            end, track = retrim(c, tuck, s.t)
        if end is not None and end != tuck.end:  # the trimmed tuck is the flight's from now on
            tuck = self._tuck = replace(tuck, end=end)
        events: tuple[tuple[str, float], ...] = ()
        if self._apex is None and c.estimate.body_vz <= 0.0 and s.t >= tuck.end_time:
            self._apex = s.t
            events = (("apex", s.t),)
        if self._apex is not None and self._extend is None and s.t >= self._apex + plan.descent_delay:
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
        limit = cfg.knee_torque_rate_limit  # N·m/s, from push start to touchdown
        knees = slewed(knees, math.inf if limit is None else limit)
        hips = blended_hips(c, length, rate, self._hips, t_ref)
        commands = pack_commands(hips, knees, c.wheels.spin(s))
        return LawOutput(commands, events, leg_length=length, predicted_apex=predicted, apex_track=track)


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


def carried_error(c: LawContext, tuck: kinematics.Tuck, t: float) -> float:
    """The leg's tracking error (m, measured length less ``tuck``'s reference at ``t`` s) the
    plan expects still there at the apex: its ``tracking_carry`` share, grown over the
    re-trims' window (:func:`carry_weight`)."""
    share = c.jump_plan.tracking_carry
    if share == 0.0:
        return 0.0
    error = c.apex_estimate.length - float(tuck.tuck_lengths(np.array([t]))[0])
    return share * carry_weight(tuck, t) * error


def brake_end_trim(c: LawContext, tuck: kinematics.Tuck, t: float) -> tuple[float, float | None]:
    """The first trim, at the brake's end (``t`` s), from the controller's apex estimate:
    (the tuck's length m, the wheels' apex predicted for the untrimmed ``tuck`` m or None)."""
    carry = carried_error(c, tuck, t)
    predicted = c.apex_estimate.wheel_apex(t, _carried(tuck, carry))
    return trimmed_tuck(c, tuck, t, predicted, carry=carry), predicted


def retrim(c: LawContext, tuck: kinematics.Tuck, t: float) -> tuple[float | None, tuple[float, float] | None]:
    """A later trim at ``t`` (s): (the tuck's new length m or None, a point of the apex track
    or None). A plan without a nominal apex records its prediction now (the controller's
    ``apex_track``); one with ``apex_drift`` re-solves the tuck's length for the nominal
    robot's prediction at this time after lift-off. None of them ``RETRIM_STOP`` before the
    tuck's end or later."""
    if t >= tuck.end_time - RETRIM_STOP:
        return None, None
    plan = c.jump_plan
    after = t - c.events["liftoff"]  # s
    carry = carried_error(c, tuck, t)
    predicted = c.apex_estimate.wheel_apex(t, _carried(tuck, carry))
    if predicted is None:
        return None, None
    if plan.flight_apex is None:
        return None, (after, predicted)
    if not plan.apex_drift:
        return None, None
    times, drifts = zip(*plan.apex_drift, strict=True)
    if not times[0] <= after <= times[-1]:
        return None, None
    goal = plan.flight_apex + float(np.interp(after, times, drifts))
    if abs(predicted - goal) <= TRIM_DEADBAND:
        return None, None
    return trimmed_tuck(c, tuck, t, predicted, goal, carry), None


def trimmed_tuck(
    c: LawContext,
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
    expected ``carry`` m off its reference (:func:`carried_error`)."""
    plan, spec = c.jump_plan, c.spec
    if goal is None:
        goal = plan.flight_apex
    if goal is None or predicted is None or predicted == goal:
        return plan.tuck_length
    shortest = leg_range.shortest_leg(spec)
    lo = min(plan.tuck_length, shortest)
    hi = max(plan.tuck_length, shortest + TRIM_TOP * (spec.max_length - shortest))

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


__all__ = [
    "NO_BLEND",
    "HipBlend",
    "SmoothTuckFlight",
    "StiffTuckFlight",
    "TakeOff",
    "blended_hips",
    "brake_end_trim",
    "carried_error",
    "carry_weight",
    "flight_knee_offset",
    "hip_blend",
    "retrim",
    "trimmed_tuck",
]
