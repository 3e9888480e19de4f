"""The laws of a jump: what a push, flight or landing law is given and what it gives back. No MuJoCo.

A :class:`~wheeljump.jump_plan.JumpPlan` names a push profile (driven by
:class:`~wheeljump.push_off.PushOff`), one :class:`FlightLaw` and one :class:`LandingLaw`.
The :class:`~wheeljump.controller.Controller` calls the law of its phase every control step
with itself as the law's :class:`LawContext` and the state snapshot; the law returns a
:class:`~wheeljump.commands.LawOutput`: its six drive commands and what it observed (events,
the apex it predicts, a new leg height target), as values. The controller owns its state
and applies them; a law never writes it. A law keeps the state of one jump (its leg
reference, its trims) and resets it when its phase starts, as a push profile does.

The laws:

- flight (:mod:`wheeljump.flight`): :class:`StiffTuckFlight` (the baselines),
  :class:`SmoothTuckFlight` (BOTP plans);
- landing (:mod:`wheeljump.landing`): :class:`CompliantLanding`, :class:`SoftLanding`
  (its leg paths :class:`Glide`, :class:`Approach` and :class:`Stroke` in
  :mod:`wheeljump.landing_paths`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, ClassVar, Protocol

from wheeljump.contact import airborne
from wheeljump.flight import SmoothTuckFlight, StiffTuckFlight, carry_weight
from wheeljump.landing import CompliantLanding, SoftLanding
from wheeljump.landing_paths import Approach, Glide, Stroke

if TYPE_CHECKING:
    from wheeljump.commands import Commands, LawOutput
    from wheeljump.contact import ContactThresholds
    from wheeljump.drive import DriveCommand
    from wheeljump.estimation import ApexEstimate, CommandTiming, WeightEstimate
    from wheeljump.jump_plan import ControllerConfig, JumpPlan
    from wheeljump.postures import HeightTrajectory, PostureTable
    from wheeljump.robot import RobotSpec
    from wheeljump.sensors import State
    from wheeljump.state_estimation import Estimate
    from wheeljump.wheel_balance import WheelBalance


class LawContext(Protocol):
    """What a law may read of the controller (the :class:`~wheeljump.controller.Controller` is
    one): read-only attributes, and methods that compute from them without changing them.

    A law reads the robot's spec and the controller's config, the plan of the jump under way,
    the posture table, the control period and the drives' known delay, the jump's events so far
    (push start, lift-off, touchdown), the current leg height target, the estimates (the CoM's
    flight, the weight measured standing) and the wheels' balance (for their torques). It
    never assigns to them nor calls what changes them (``ApexEstimate.add``,
    ``WheelBalance.anchor``, ``set_speed``, ``sent``): what it has to say goes in its
    :class:`~wheeljump.commands.LawOutput`.
    """

    @property
    def spec(self) -> RobotSpec: ...
    @property
    def cfg(self) -> ControllerConfig: ...
    @property
    def jump_plan(self) -> JumpPlan: ...
    @property
    def postures(self) -> PostureTable: ...
    @property
    def timing(self) -> CommandTiming: ...
    @property
    def phase(self) -> int: ...  # the controller's (trajectory.PHASE_NAMES)
    @property
    def estimate(self) -> Estimate: ...  # the body's vertical speed, the wheels' ground forces
    @property
    def thresholds(self) -> ContactThresholds: ...  # N, a wheel's ground force off / on the ground
    @property
    def dt(self) -> float: ...  # s, the control period
    @property
    def cut_lead(self) -> float: ...  # s, a command's delay plus the torque lag's time constant
    @property
    def stance_length(self) -> float: ...  # m, the leg the robot stands at
    @property
    def reach(self) -> float: ...  # m, the push ends at this leg length at the latest
    @property
    def push_start(self) -> float: ...  # s
    @property
    def tuck_time(self) -> float: ...  # s, the flight's tuck duration
    @property
    def leg_reduced_mass(self) -> float: ...  # kg, the knee's
    @property
    def events(self) -> Mapping[str, float]: ...  # s, by name
    @property
    def height(self) -> HeightTrajectory: ...  # the leg height target
    @property
    def apex_estimate(self) -> ApexEstimate: ...
    @property
    def weight(self) -> WeightEstimate: ...
    @property
    def wheels(self) -> WheelBalance: ...

    def gravity_knee_torque(self, q_knee: float) -> float:
        """Knee torque (N·m, negative) that carries the weight at knee angle ``q_knee`` (rad)."""
        ...

    def reference(self, t: float) -> float:
        """The time (s) a reference is read at for a command sent at ``t`` (s)."""
        ...

    def leg_length(self, s: State) -> float:
        """Mean leg length (m) from the measured knee angles."""
        ...

    def leg_rate(self, s: State) -> float:
        """Mean leg extension rate (m/s) from the measured knees."""
        ...

    def joint_commands(
        self, length: float, rate: float, kp: float, kd: float, knee_offset: float = 0.0
    ) -> tuple[list[DriveCommand], list[DriveCommand]]:
        """(hip, knee) drive commands on the squat posture at ``length`` (m) moving at ``rate``."""
        ...

    def stance(
        self,
        s: State,
        length: float,
        rate: float,
        kp: float,
        kd: float,
        knee_offset: float = 0.0,
        knee_rate: float = math.inf,
        measured_posture: bool = False,
    ) -> Commands:
        """Six commands balancing on the wheels with the legs on the posture at ``length``."""
        ...


class FlightLaw(Protocol):
    """How the legs move between lift-off and touchdown (:mod:`wheeljump.flight`)."""

    slew_limited: ClassVar[bool]  # push and flight knee commands slew-limited

    def liftoff(
        self, c: LawContext, s: State, t: float, length: float, rate: float, released: bool
    ) -> float | None:
        """The lift-off time (s) if the push ends in this step, else None.

        ``t`` is the time since push start (s), ``length`` the leg length (m), ``rate``
        its extension rate (m/s), ``released`` whether the push torque has reached zero.
        """

    def start(self, c: LawContext, s: State, length: float, rate: float, t0: float) -> None:
        """Begin the flight at lift-off time ``t0`` (s, at or before ``s.t``)."""

    def step(self, c: LawContext, s: State) -> LawOutput:
        """A flight step: its commands, the reference leg length (m, ``leg_length``), the
        ``apex`` event when the apex passes and the flight's apex predictions; references
        are read at ``c.reference(s.t)``, when the commands will act."""


class LegTrajectory(Protocol):
    """A leg length reference in time (:class:`~wheeljump.postures.HeightTrajectory`)."""

    def at(self, t: float) -> tuple[float, float]:
        """(length m, rate m/s) at ``t`` (s)."""

    def accel(self, t: float) -> float:
        """Length acceleration (m/s^2) at ``t`` (s)."""


class LandingLaw(Protocol):
    """How the robot meets the ground and gets back to its stance (:mod:`wheeljump.landing`)."""

    def descent(self, c: LawContext, t: float, length: float) -> LegTrajectory:
        """The leg's reference from the apex, at ``t`` (s) and length ``length`` (m), to the
        touchdown."""

    def touchdown(self, c: LawContext, s: State, length: float) -> LawOutput:
        """The touchdown step; ``length`` (m) is the leg reference at touchdown."""

    def step(self, c: LawContext, s: State) -> LawOutput:
        """A step after touchdown."""


__all__ = [
    "Approach",
    "CompliantLanding",
    "FlightLaw",
    "Glide",
    "LandingLaw",
    "LawContext",
    "LegTrajectory",
    "SmoothTuckFlight",
    "SoftLanding",
    "StiffTuckFlight",
    "Stroke",
    "airborne",
    "carry_weight",
]
