"""The joints' damping designed on the closed loop: every balance mode within the margin. No MuJoCo.

The hips' and knees' PD gains of a :class:`~wheeljump.jump_plan.ControllerConfig` are
checked on the balance's closed loop with the joints in it (:mod:`closed_loop`) at the
postures the robot balances in: the deepest squat (its landings compress towards it), the
default take-off posture (:func:`wheeljump.leg_range.squat_length`, where it holds before a
push) and the stance. A leg longer than the stance is only passed through in the push and
the flight, where the wheels are free and the balance is off, so it is not a balance
posture (the model is also pessimistic there: TITA at its longest leg shows a 14 Hz mode at
damping -0.04, and stands there in MuJoCo with a push). Where a
mode is outside the margin (:func:`closed_loop.within_margin`), typically a heavy body
pitching against its legs on joints too soft for the balance's pitch-rate feedback, the
hips' and the knees' damping are raised together along
:data:`DAMPING_STEPS` to the first that puts every mode inside it, each up to what its
drive can run: the damping's time constant on the inertia it moves (the body's about the
hip axis, the mass above the knee along the leg) no shorter than :data:`MIN_DAMPING_STEPS`
control periods, and the damping torque at :data:`REFERENCE_RATE` within the joint's
torque limit. A config already inside the margin is returned as it is. A robot no step
can stabilise is refused (:class:`UnstableRobot`, one line naming the mode and the spec
fields that would help).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

from wheeljump import closed_loop, joint_gains, leg_range
from wheeljump.errors import InputError
from wheeljump.jump_plan import ControllerConfig, stance_of
from wheeljump.robot import RobotSpec

DAMPING_STEPS = (1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0)  # hip kd multipliers tried
MIN_DAMPING_STEPS = 5.0  # control periods: the hips' damping time constant I / kd at least
REFERENCE_RATE = 2.0  # rad/s of hip speed whose damping torque must stay within the limit


class UnstableRobot(InputError):
    """No hip damping the drives can run puts every balance mode within the margin."""


@dataclass(frozen=True)
class PostureModes:
    """The closed loop's modes at one leg length."""

    label: str  # "deepest squat", "take-off", "stance"
    length: float  # m
    modes: tuple[closed_loop.Mode, ...]  # least damped first


def design_lengths(spec: RobotSpec, cfg: ControllerConfig) -> tuple[tuple[str, float], ...]:
    """(label, leg length m) of the postures the design checks: the deepest squat, the
    default take-off posture and the stance (the module's text)."""
    lo, hi = leg_range.stroke(spec)
    stance = min(max(stance_of(spec, cfg), lo), hi)
    return (
        ("deepest squat", lo),
        ("take-off", min(leg_range.squat_length(spec), stance)),
        ("stance", stance),
    )


def posture_modes(spec: RobotSpec, cfg: ControllerConfig) -> tuple[PostureModes, ...]:
    """The closed loop's modes at each of :func:`design_lengths`."""
    return tuple(
        PostureModes(lab, x, closed_loop.modes(spec, cfg, x)) for lab, x in design_lengths(spec, cfg)
    )


def max_damping(spec: RobotSpec, cfg: ControllerConfig) -> tuple[float, float]:
    """The largest (hip, knee) damping (N·m·s/rad, each joint) the drives can run: its time
    constant on the inertia it moves at least :data:`MIN_DAMPING_STEPS` control periods
    (the hip: half the body's inertia about the hip axis; the knee: at the stance), its
    torque at :data:`REFERENCE_RATE` within the joint's torque limit."""
    period = MIN_DAMPING_STEPS * spec.sim.timestep
    stance = design_lengths(spec, cfg)[2][1]
    act = spec.actuators
    hip = min(0.5 * joint_gains.body_inertia_about_hip(spec) / period, act.hip_torque_limit / REFERENCE_RATE)
    knee = min(joint_gains.knee_inertia(spec, stance) / period, act.knee_torque_limit / REFERENCE_RATE)
    return hip, knee


def _inside(spec: RobotSpec, cfg: ControllerConfig) -> bool:
    return all(closed_loop.within_margin(p.modes) for p in posture_modes(spec, cfg))


@lru_cache(maxsize=64)
def stabilised(spec: RobotSpec, cfg: ControllerConfig) -> ControllerConfig:
    """``cfg`` with the least joint damping of :data:`DAMPING_STEPS` that puts every mode of
    :func:`posture_modes` within the margin (``cfg`` itself where it already is)."""
    if _inside(spec, cfg):
        return cfg
    top_hip, top_knee = max_damping(spec, cfg)
    for step in DAMPING_STEPS[1:]:
        hip_kd = min(step * cfg.hip_kd, max(top_hip, cfg.hip_kd))
        knee_kd = min(step * cfg.knee_kd, max(top_knee, cfg.knee_kd))
        trial = replace(cfg, hip_kd=hip_kd, knee_kd=knee_kd)
        if _inside(spec, trial):
            return trial
    worst = min((m for p in posture_modes(spec, trial) for m in p.modes), key=lambda m: m.damping)
    raise UnstableRobot(
        f"this robot's balance cannot be stabilised: its {worst.describe()} stays outside the margin "
        f"(damping >= {closed_loop.MIN_DAMPING}, decay >= {closed_loop.MIN_DECAY} 1/s) with the hips' "
        f"and knees' damping up to {top_hip:.3g} and {top_knee:.3g} N·m·s/rad; larger [actuators] "
        "hip_torque_limit and knee_torque_limit, a shorter [sim] timestep, or a lighter or more "
        "compact [body] (mass, size) would help"
    )


__all__ = [
    "DAMPING_STEPS",
    "PostureModes",
    "UnstableRobot",
    "design_lengths",
    "max_damping",
    "posture_modes",
    "stabilised",
]
