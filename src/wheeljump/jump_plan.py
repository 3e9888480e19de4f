"""What the controller is given: its config (gains and timings) and the plan of a jump. No MuJoCo.

A :class:`JumpPlan` (made by :mod:`wheeljump.plans`) names the push profile
(:mod:`wheeljump.profiles`), the flight law (:mod:`wheeljump.flight`) and the landing law
(:mod:`wheeljump.landing`) of one jump, its postures and what it knows of its nominal robot;
it carries the :class:`ControllerConfig` the controller runs it with.
:mod:`joint_gains` designs the config's joint gains for each robot.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from wheeljump import balance, leg_range
from wheeljump.flight import StiffTuckFlight
from wheeljump.landing import CompliantLanding

if TYPE_CHECKING:
    from wheeljump.laws import FlightLaw, LandingLaw
    from wheeljump.profiles import PushProfile
    from wheeljump.robot import RobotSpec


@dataclass(frozen=True)
class ControllerConfig:
    """Gains and timings of the phase machine and its laws (named, documented constants)."""

    hip_kp: float = 150.0  # N·m/rad
    hip_kd: float = 3.0  # N·m·s/rad
    knee_kp: float = 300.0  # N·m/rad
    knee_kd: float = 5.0  # N·m·s/rad
    landing_knee_kp: float = 60.0  # N·m/rad, compliant legs at touchdown (overdamped)
    landing_knee_kd: float = 8.0  # N·m·s/rad
    stance_length: float | None = None  # m, leg length when standing; None: the robot's
    # (leg_range.stance_length, a share of its stroke)
    squat_time: float = 0.5  # s, duration of a stance height change (minimum jerk)
    settle_time: float = 0.1  # s, balance before the squat starts
    hold_time: float = 0.1  # s, hold at the take-off posture before the push
    tuck_time: float = 0.08  # s, tuck start length -> tuck length (quintic from the
    # extension rate at the tuck start; longer tucks overshoot into the straight-leg stop)
    extension_ratio: float = 0.9  # after the push, the knees stay passive until the leg
    # reaches this fraction of its reach (or stops extending); then the tuck starts
    extend_time: float = 0.10  # s, tuck length -> landing length, started at the apex
    landing_hold_time: float = 0.4  # s, compliant hold after touchdown before rising
    # Each wheel's estimated ground force (state_estimation.StateEstimator), in shares of the
    # robot's weight: both below the first, off the ground (contact.airborne); either above the
    # second, on it (contact.ContactSpells). Apart by more than the estimate errs in flight.
    liftoff_weight_share: float = 0.25
    touchdown_weight_share: float = 0.4
    touchdown_confirm_time: float = 0.001  # s a wheel's force must stay above the touchdown
    # threshold for a touchdown with the body coming down: two estimates, not one (a spike of the
    # estimate in a violent tuck reads as a contact for one step)
    contact_dwell_time: float = 0.005  # s a change of the wheels' contact must last: a lift-off
    # seen from the wheels' forces is withdrawn if a wheel is back on the ground within it (the
    # flight flying meanwhile), a touchdown with the body not coming down waits for it, the
    # wheels off the ground for it before the push are a hop (controller.Controller); a clean
    # take-off or landing is not delayed by it
    knee_torque_rate_limit: float | None = None  # N·m/s, knee command slew of the
    # slew-limited flight laws (smooth plans), from push start to touchdown; None: no limit
    smooth_flight_knee_kp: float = 40.0  # N·m/rad, flight knee gains of smooth plans: soft
    smooth_flight_knee_kd: float = 1.0  # N·m·s/rad  (the feed-forward does the tracking)
    brake_time: float = 0.05  # s, smooth plans: stop the leg's extension after lift-off
    flight_spin_time: float = 0.05  # s, time constant of the wheels' spin hold in a rolling flight
    reach_ratio: float = 0.97  # the braking leg stays within this fraction of its reach
    balance: balance.BalanceConfig = field(default_factory=balance.BalanceConfig)


@dataclass(frozen=True)
class JumpPlan:
    """Everything the controller needs to jump (made by :mod:`plans`).

    The profile and the laws keep the state of the jump they drive (reset when
    their phase starts): run one jump of a plan at a time.
    """

    squat_length: float  # m, take-off posture
    tuck_length: float  # m, leg length at the top of the flight
    landing_length: float  # m, leg length at touchdown
    profile: PushProfile
    flight: FlightLaw = field(default_factory=StiffTuckFlight)
    landing: LandingLaw = field(default_factory=CompliantLanding)
    tuck_time: float | None = None  # s, flight tuck duration (None: the config's)
    config: ControllerConfig = field(default_factory=ControllerConfig)  # the controller's
    flight_apex: float | None = None  # m, the wheels' apex this plan reaches on the nominal robot
    # (predicted as in flight, flight.SmoothTuckFlight); the tuck is trimmed by a robot's
    # difference from it. None: the plan's tuck, untrimmed.
    descent_delay: float = 0.0  # s the legs hold the tuck after the apex before the landing's
    # descent (a rolling jump over an obstacle: until the wheels are past it; moving.Crossing)
    apex_drift: tuple[tuple[float, float], ...] | None = None  # (s after lift-off, m): the
    # nominal robot's predicted apex less ``flight_apex`` at its re-trims (Controller.apex_track);
    # a robot's flight re-trims to them. None: one trim, at the brake's end.
    cut_share: float | None = None  # the nominal robot's momentum per unit of body speed in the
    # push (Controller.cut_share): a robot that carries another share pushes on to a body speed
    # scaled by the ratio (the cut on the momentum). None: the cut on the body's speed alone.
    push_rate_ratio: float | None = None  # the nominal robot's body speed per unit of the leg's
    # extension rate in the push (estimation.ApexEstimate.push_ratio): a robot with another one
    # has other links, and its flight's apex predictions scale the leg's motion by the ratio.
    # None: the spec's links.
    tracking_carry: float = 0.0  # the share of the leg's tracking error (measured less the
    # tuck's reference) the flight's trims expect still there at the apex (flight.SmoothTuckFlight):
    # 1 for an error that stays (a joint's friction), 0 for one the drive's PD takes out in time


def stance_of(spec: RobotSpec, cfg: ControllerConfig) -> float:
    """The leg (m) ``spec`` stands at under ``cfg``: the config's, else the robot's own."""
    return leg_range.stance_length(spec) if cfg.stance_length is None else cfg.stance_length


__all__ = ["ControllerConfig", "JumpPlan", "stance_of"]
