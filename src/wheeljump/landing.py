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
  the ground slowly; its path from the apex planned by
  :class:`~wheeljump.landing_paths.DescentPlanner`) and a planned stop within the leg's
  stroke (:class:`~wheeljump.landing_paths.Stroke`).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

from wheeljump import leg_range
from wheeljump.commands import LawOutput
from wheeljump.landing_paths import STROKE_SHARE, DescentPlanner, Stroke, knee_deceleration, landing_floor
from wheeljump.postures import HeightTrajectory

if TYPE_CHECKING:
    from wheeljump.laws import LawContext, LegTrajectory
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
        height = hold.then(c.stance_length, s.t + cfg.landing_hold_time, cfg.squat_time)
        return LawOutput(c.stance(s, length, 0.0, cfg.landing_knee_kp, cfg.landing_knee_kd), height=height)

    def step(self, c: LawContext, s: State) -> LawOutput:
        cfg = c.cfg
        t_ref = c.reference(s.t)  # the commands act then: references and gain switch
        length, rate = c.height.at(t_ref)
        if t_ref < c.events["touchdown"] + cfg.landing_hold_time:
            return LawOutput(c.stance(s, length, rate, cfg.landing_knee_kp, cfg.landing_knee_kd))
        return LawOutput(c.stance(s, length, rate, cfg.knee_kp, cfg.knee_kd))


@dataclass
class SoftLanding:
    """A velocity-matched touchdown and a planned stop.

    From the apex the leg glides (:class:`~wheeljump.landing_paths.Glide`, the least-jerk
    path, planned by :class:`~wheeljump.landing_paths.DescentPlanner`) so that at the
    touchdown the controller predicts (the CoM's measured parabola,
    :class:`~wheeljump.estimation.ApexEstimate`) the wheels fall at only ``1 - matching``
    of the body's speed: the unsprung wheels and axles, whose impact no leg force can
    soften, meet the ground slowly. The glide keeps the knees' inertial feed-forward within
    their torque and slew limits, so the leg follows it and the touchdown comes when it was
    predicted; a robot that cannot glide the plan's way degrades continuously (less
    matching, a shorter leg, as far as its stroke can still stop the body). After
    touchdown the leg compresses along :class:`~wheeljump.landing_paths.Stroke` from the
    measured speed, the knees carrying the weight plus the planned deceleration (their
    gravity feed-forward scaled by ``1 + a / g``) on a soft PD, every knee command
    slew-limited, the hips on the leg as it is; then a hold and the rise to the stance
    length. When no glide fits the knees' limits, the plan's extension, hold and matched
    retraction (:class:`~wheeljump.landing_paths.Approach`); when the fall does not fit
    those either, the compliant descent.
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
        """The leg's path from the apex to the touchdown (:class:`DescentPlanner`)."""
        return DescentPlanner(self.matching, self.retract_time).path(c, t, length)

    def touchdown(self, c: LawContext, s: State, length: float) -> LawOutput:
        spec = c.spec
        floor = landing_floor(spec)
        length = c.leg_length(s)  # the measured leg: the stroke starts where the leg is
        distance = max(STROKE_SHARE * (length - floor), 1e-3)
        rate = c.cfg.knee_torque_rate_limit or math.inf
        # N·m per knee: the weight measured standing (the spec's scaled), not the spec's
        self._load = c.weight.ratio()
        weight_torque = abs(c.gravity_knee_torque(c.postures.at(length)[1])) * self._load
        speed = max(-c.estimate.body_vz, 0.0)
        # The knees' torque limit caps the deceleration; a leg that meets the ground already
        # short (a late touchdown) then uses more of its stroke, down to its shortest length.
        a_max = max(knee_deceleration(spec, weight_torque), 0.0)
        ramp = 0.0
        for _ in range(3):  # the ramp depends on the deceleration it ramps to
            a = min(Stroke(speed, distance, ramp).deceleration, a_max)
            ramp = 0.0 if rate == math.inf else weight_torque * (1.0 + a / spec.gravity) / rate
        if Stroke(speed, distance, ramp).deceleration > a_max > 0.0:
            needed = speed * speed / (2.0 * a_max) + 0.5 * speed * ramp  # m, the stop at a_max
            distance = min(needed, max(length - leg_range.shortest_leg(spec), distance))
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
        speeds.append(c.estimate.body_vz)
        u = c.reference(s.t) - self._t0
        fall = -c.estimate.body_vz  # m/s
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
            height = rise = held.then(c.stance_length, t_ref + hold, cfg.squat_time)
        length, rate = height.at(t_ref)
        return LawOutput(c.stance(s, length, rate, cfg.knee_kp, cfg.knee_kd, 0.0, rate_limit), height=rise)


__all__ = ["CompliantLanding", "SoftLanding"]
