"""Flight and landing laws: the strategies a jump plan picks for those phases. No MuJoCo here.

A :class:`~wheeljump.controller.JumpPlan` names one flight law and one landing
law; the :class:`~wheeljump.controller.Controller` calls them with itself as
the context (its config, posture table, joint PD and feed-forward helpers).
A law keeps the state of one jump (its leg length reference, whether the apex
was seen) and resets it when its phase starts, as a push profile does.

Flight laws decide when the push-off ends (:meth:`FlightLaw.liftoff`), set up
the flight's leg reference (:meth:`FlightLaw.start`) and give the hip and knee
torques of each flight step (:meth:`FlightLaw.step`):

- :class:`StiffTuckFlight`, for the baselines (the W-JBD spring, the velocity
  cut): flight starts when the leg is nearly straight (or stops extending);
  stiff knee PD on a quintic tuck from the measured extension rate, then the
  extension to the landing length from the apex (torque steps on purpose).
- :class:`SmoothTuckFlight`, for BOTP plans: flight starts when the profile's
  release ramp ends (a time interpolated within the control step, so the jump
  is a continuous function of the plan; wheel-contact sensing proved chaotic:
  the wheels bounce on and off the ground for a few ms around lift-off). The
  leg follows a :class:`kinematics.Tuck` (brake the extension within the reach,
  which also lifts the wheels if they are still down, then a minimum-jerk
  tuck), tracked by an inertial feed-forward (the reduced mass of the wheel,
  axle and calf against the rest, times the reference acceleration) plus a
  soft PD. Its knee commands, from push start to touchdown, are slew-limited
  to the config's ``knee_torque_rate_limit``.

The landing law :class:`CompliantLanding` takes over at touchdown: compliant
knees for ``landing_hold_time``, then back up to the stance length.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar, Protocol

from wheeljump import kinematics
from wheeljump.drive import DriveCommand
from wheeljump.postures import HeightTrajectory

if TYPE_CHECKING:
    from wheeljump.controller import Controller, State

# A control step's six drive commands (ordered like controller.ACTUATORS)
Commands = tuple[DriveCommand, DriveCommand, DriveCommand, DriveCommand, DriveCommand, DriveCommand]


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


class LandingLaw(Protocol):
    """How the robot takes the touchdown and gets back to its stance."""

    def touchdown(self, c: Controller, s: State, length: float) -> Commands:
        """Commands of the touchdown step; ``length`` (m) is the leg reference at touchdown."""

    def step(self, c: Controller, s: State) -> Commands:
        """Commands of a step after touchdown."""


@dataclass
class StiffTuckFlight:
    """Baseline flight: a quintic tuck from the lift-off extension rate, stiff knee PD."""

    slew_limited: ClassVar[bool] = False
    apex_seen: bool = field(default=False, init=False)
    _ref: HeightTrajectory | None = field(default=None, init=False, repr=False)

    def liftoff(
        self, c: Controller, s: State, t: float, length: float, rate: float, released: bool
    ) -> float | None:
        if length >= c.reach or (released and rate <= 0.0):
            return s.t
        return None

    def start(self, c: Controller, s: State, length: float, rate: float, t0: float) -> None:
        plan = c.jump_plan
        self._ref = HeightTrajectory(length, plan.tuck_length, s.t, c.tuck_time, max(rate, 0.0))
        self.apex_seen = False

    def step(self, c: Controller, s: State) -> tuple[list[DriveCommand], list[DriveCommand], float]:
        plan, cfg, ref = c.jump_plan, c.cfg, self._ref
        assert ref is not None, "start() sets the reference"
        in_flight = s.t - c.events["liftoff"]
        t_ref = c.reference(s.t)
        if not self.apex_seen and s.base_vz <= 0.0 and in_flight >= c.tuck_time:
            self.apex_seen = True
            c.events["apex"] = s.t
            tuck_now, _ = ref.at(t_ref)
            ref = self._ref = HeightTrajectory(tuck_now, plan.landing_length, t_ref, cfg.extend_time)
        length, rate = ref.at(t_ref)
        # No weight on the legs in flight: take the gravity feed-forward off again.
        ff = c.gravity_knee_torque(c.postures.at(length)[1])
        hips, knees = c.joint_commands(length, rate, cfg.knee_kp, cfg.knee_kd, knee_offset=-ff)
        return hips, knees, length


@dataclass
class SmoothTuckFlight:
    """BOTP flight: brake and tuck (:class:`kinematics.Tuck`), inertial feed-forward, soft PD."""

    slew_limited: ClassVar[bool] = True
    apex_seen: bool = field(default=False, init=False)
    _tuck: kinematics.Tuck | None = field(default=None, init=False, repr=False)
    _extend: HeightTrajectory | None = field(default=None, init=False, repr=False)

    def liftoff(
        self, c: Controller, s: State, t: float, length: float, rate: float, released: bool
    ) -> float | None:
        end = c.jump_plan.profile.release_end()
        if end is not None and t + c.dt >= end:  # the release ramp ends within this step
            return c.push_start + end
        if length >= c.reach or (released and rate <= 0.0):  # pushed to the reach first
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

    def step(self, c: Controller, s: State) -> tuple[list[DriveCommand], list[DriveCommand], float]:
        plan, cfg, tuck = c.jump_plan, c.cfg, self._tuck
        assert tuck is not None, "start() sets the tuck"
        t_ref = c.reference(s.t)
        if not self.apex_seen and s.base_vz <= 0.0 and s.t >= tuck.end_time:
            self.apex_seen = True
            c.events["apex"] = s.t
            self._extend = HeightTrajectory(plan.tuck_length, plan.landing_length, t_ref, cfg.extend_time)
        if self._extend is None:
            length, rate, acc = tuck.at(t_ref)
        else:
            length, rate = self._extend.at(t_ref)
            acc = self._extend.accel(t_ref)
        qk = c.postures.at(length)[1]
        # No weight on the legs in flight (take the gravity feed-forward off again); the
        # inertial one makes the leg follow the reference without stiff gains.
        ff = c.leg_reduced_mass * acc * kinematics.dlength_dknee(c.spec, qk) - c.gravity_knee_torque(qk)
        kp, kd = cfg.smooth_flight_knee_kp, cfg.smooth_flight_knee_kd
        hips, knees = c.joint_commands(length, rate, kp, kd, knee_offset=ff)
        return hips, knees, length


@dataclass
class CompliantLanding:
    """Compliant knees (``landing_knee_kp/kd``) for ``landing_hold_time``, then a smooth rise
    to the stance length with the stance gains."""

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
