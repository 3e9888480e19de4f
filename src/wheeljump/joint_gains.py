"""The joints' PD gains designed from the inertia they move. No MuJoCo.

A joint's PD loop (``kp`` N·m/rad, ``kd`` N·m·s/rad) on a load of inertia ``I`` (kg m^2) is
a second-order system of natural frequency ``w = sqrt(kp / I)`` and damping ratio
``z = kd / (2 sqrt(kp I))``. Each gain pair of a
:class:`~wheeljump.jump_plan.ControllerConfig` is designed to a target ``(w, z)`` on the
load of its phase (:func:`loads`):

- ``hip``: the body pitching about the hip axis (its pitch inertia about its CoM plus its
  mass times the CoM's distance from the axis squared), shared by the two hips, plus each
  hip's rotor;
- ``knee`` (stance, squat and push) and ``landing_knee`` (the compliant touchdown): the mass
  above each knee (half the robot less the leg below the knee) moved along the leg,
  ``m (dL/dq)^2`` at the middle of the leg's range (:func:`design_length`), plus the rotor;
- ``smooth_flight_knee``: the leg swinging against the body in the air, the reduced mass of
  the masses above and below the knee, ``m_r (dL/dq)^2``, plus the rotor.

The targets (:func:`targets`) are the dynamics the config's gains give on the robot they
were tuned on (:data:`REFERENCE`, the paper's robot): its hips 8.8 Hz at damping 0.55, its
knees 9.7 Hz at 0.51, landing 4.3 Hz at 1.81, flight 6.4 Hz at 0.50. Another robot gets the
same dynamics through its own inertia: at the target ``kp`` and ``kd`` scale with the load.
The hips must also hold the legs against the knees' push: their stiffness is at least what
holds the posture against the knee's peak torque with the reference robot's error
(:func:`hip_holding_stiffness`), a light body on strong knees getting a higher frequency.
Two bounds then lower the frequency, keeping the damping ratio:

- the drive's torque: the PD alone reaches the joint's torque limit at an error no smaller
  than :data:`FULL_TORQUE_ERROR`;
- the drive's period: ``w dt <= MAX_FREQUENCY_STEP`` at the physics step ``dt`` the drive's
  PD runs at.

The reference robot's gains come out as they are. :mod:`hip_design` then checks the
balance's closed loop with these joints in it and raises their damping where a mode needs it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

from wheeljump import kinematics
from wheeljump.jump_plan import ControllerConfig
from wheeljump.robot import DEFAULT_ROBOT, RobotSpec

REFERENCE = DEFAULT_ROBOT  # the robot ControllerConfig's gains were tuned on
FULL_TORQUE_ERROR = 0.1  # rad: a PD error below this asks no more than the torque limit
MAX_FREQUENCY_STEP = 0.2  # rad: the PD's natural frequency times the drive's period at most
# Gain pair -> (stiffness field, damping field, joint group of its torque limit)
PAIRS: dict[str, tuple[str, str, str]] = {
    "hip": ("hip_kp", "hip_kd", "hip"),
    "knee": ("knee_kp", "knee_kd", "knee"),
    "landing_knee": ("landing_knee_kp", "landing_knee_kd", "knee"),
    "smooth_flight_knee": ("smooth_flight_knee_kp", "smooth_flight_knee_kd", "knee"),
}


@dataclass(frozen=True)
class Target:
    """A PD loop's natural frequency and damping ratio."""

    frequency: float  # rad/s
    damping: float  # damping ratio

    @classmethod
    def of(cls, kp: float, kd: float, inertia: float) -> Target:
        w = math.sqrt(kp / inertia)
        return cls(w, kd / (2.0 * inertia * w))


@dataclass(frozen=True)
class Designed:
    """One gain pair as designed: the load, the target, what bounded it, the gains."""

    inertia: float  # kg m^2, the load of one joint
    target: Target
    frequency: float  # rad/s, as bounded
    bound: str | None  # "torque" or "period" where a bound lowered the frequency, else None
    kp: float  # N·m/rad
    kd: float  # N·m·s/rad


def design_length(spec: RobotSpec) -> float:
    """The leg length (m) the knees' loads are taken at: the middle of the leg's range, where
    the squats and pushes work (a fixed length would be a nearly straight leg on a small robot)."""
    return 0.5 * (spec.leg.min_length + spec.max_length)


def body_inertia_about_hip(spec: RobotSpec) -> float:
    """The body's pitch inertia about the hip axis (kg m^2): about its CoM plus its mass
    times the CoM's distance from the axis squared."""
    b = spec.body
    bx, bz = kinematics.body_com_offset(spec)
    return b.mass * (b.size[0] ** 2 + b.size[2] ** 2) / 12 + b.mass * (bx * bx + bz * bz)


def legs_inertia_about_hip(spec: RobotSpec, length: float) -> float:
    """Both legs' pitch inertia about the hip axis (kg m^2) at leg length ``length`` (m): each
    part at its place (the thigh at its CoM, the knee motor at the knee, the calf at its CoM,
    wheel and axle at the axle) plus the links' own inertias where the spec gives them."""
    lg, wh = spec.leg, spec.wheel
    l1, l2 = lg.thigh_length, lg.calf_length
    cos_q = math.cos(kinematics.knee_angle(spec, length))

    def from_hip(along_calf: float) -> float:  # m^2: a point that far down the calf, from the hip
        return l1 * l1 + along_calf * along_calf + 2 * l1 * along_calf * cos_q

    thigh_com = 0.0 if lg.thigh_com is None else lg.thigh_com
    calf_com = l2 if lg.calf_com is None else lg.calf_com
    one = (
        lg.thigh_mass * thigh_com * thigh_com
        + (lg.thigh_inertia or 0.0)
        + lg.knee_motor_mass * l1 * l1
        + lg.calf_mass * from_hip(calf_com)
        + (lg.calf_inertia or 0.0)
        + (wh.mass + wh.axle_mass) * length * length
    )
    return 2 * one


def knee_inertia(spec: RobotSpec, length: float) -> float:
    """The inertia one knee moves on the ground (kg m^2) at leg length ``length`` (m): the
    mass above it (half the robot less the leg below the knee) along the leg,
    ``m (dL/dq)^2``, plus its rotor."""
    lg, wh = spec.leg, spec.wheel
    upper = spec.total_mass / 2 - (lg.calf_mass + wh.mass + wh.axle_mass)
    lever = kinematics.dlength_dknee(spec, kinematics.knee_angle(spec, length))
    return upper * lever * lever + spec.actuators.knee_armature


def loads(spec: RobotSpec) -> dict[str, float]:
    """The inertia (kg m^2) one joint of each gain pair moves (the module's list)."""
    lg, wh, act = spec.leg, spec.wheel, spec.actuators
    body = body_inertia_about_hip(spec)
    lower = lg.calf_mass + wh.mass + wh.axle_mass  # kg below each knee
    upper = spec.total_mass / 2 - lower  # kg above it
    lever = kinematics.dlength_dknee(spec, kinematics.knee_angle(spec, design_length(spec)))  # m/rad
    knee = knee_inertia(spec, design_length(spec))
    flight = upper * lower / (upper + lower) * lever * lever + act.knee_armature
    return {
        "hip": body / 2 + act.hip_armature,
        "knee": knee,
        "landing_knee": knee,
        "smooth_flight_knee": flight,
    }


def targets(cfg: ControllerConfig = ControllerConfig()) -> dict[str, Target]:
    """Each gain pair's target: what ``cfg``'s gains give on :data:`REFERENCE`'s loads."""
    ref = loads(REFERENCE)
    return {
        name: Target.of(getattr(cfg, kp), getattr(cfg, kd), ref[name]) for name, (kp, kd, _) in PAIRS.items()
    }


def hip_holding_stiffness(spec: RobotSpec, cfg: ControllerConfig) -> float:
    """The least hip stiffness (N·m/rad) that holds the posture against the knee's peak
    torque with the reference robot's error (its ``hip_kp`` over its knee's peak torque)."""
    ref_error = REFERENCE.actuators.torque_speed("knee").peak_torque / cfg.hip_kp  # rad
    return spec.actuators.torque_speed("knee").peak_torque / ref_error


def _design(
    spec: RobotSpec, cfg: ControllerConfig, name: str, inertia: float, ref_inertia: float
) -> Designed:
    kp_name, kd_name, group = PAIRS[name]
    kp0, kd0 = getattr(cfg, kp_name), getattr(cfg, kd_name)
    target = Target.of(kp0, kd0, ref_inertia)
    w_target = target.frequency
    if name == "hip":  # stiff enough to hold the legs against the knees' push
        w_target = max(w_target, math.sqrt(hip_holding_stiffness(spec, cfg) / inertia))
    by_torque = math.sqrt(spec.actuators.torque_speed(group).peak_torque / FULL_TORQUE_ERROR / inertia)
    by_period = MAX_FREQUENCY_STEP / spec.sim.timestep
    w = min(w_target, by_torque, by_period)
    if w == target.frequency:  # the target's gains scaled by the load: the reference's exactly
        ratio = inertia / ref_inertia
        return Designed(inertia, target, w, None, kp0 * ratio, kd0 * ratio)
    bound = None if w == w_target else "torque" if w == by_torque else "period"
    return Designed(inertia, target, w, bound, inertia * w * w, 2.0 * target.damping * inertia * w)


@lru_cache(maxsize=64)
def design(spec: RobotSpec, cfg: ControllerConfig) -> dict[str, Designed]:
    """Every gain pair of ``cfg`` designed for ``spec`` (the module's rules)."""
    mine, ref = loads(spec), loads(REFERENCE)
    return {name: _design(spec, cfg, name, mine[name], ref[name]) for name in PAIRS}


def designed(spec: RobotSpec, cfg: ControllerConfig) -> ControllerConfig:
    """``cfg`` with every joint gain designed for ``spec`` (``cfg`` itself on the reference)."""
    pairs = design(spec, cfg)
    fields: dict[str, Any] = {}
    for name, (kp_name, kd_name, _) in PAIRS.items():
        d = pairs[name]
        if d.kp != getattr(cfg, kp_name) or d.kd != getattr(cfg, kd_name):
            fields[kp_name], fields[kd_name] = d.kp, d.kd
    return replace(cfg, **fields) if fields else cfg


__all__ = [
    "FULL_TORQUE_ERROR",
    "MAX_FREQUENCY_STEP",
    "PAIRS",
    "REFERENCE",
    "Designed",
    "Target",
    "body_inertia_about_hip",
    "design",
    "design_length",
    "designed",
    "hip_holding_stiffness",
    "knee_inertia",
    "loads",
    "targets",
]
