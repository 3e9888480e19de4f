"""What a wheeled biped's drives must at least do: carry it standing and hold it leaning.

No MuJoCo. A spec can be well formed and still describe no robot that stands: knees too weak
to carry its weight at its stance, or wheels too weak to hold it at any lean (its balance
moves the wheels under the CoM with their torque, and what they cannot tilt back, falls).
:func:`check` refuses such a robot in one line that names the field and the least value that
would do; every command that balances a robot calls it (``wheeljump robot check`` too), and
:mod:`wheeljump.family` draws only robots it passes.

- **Knees.** Each knee carries half the weight above the axles against the leg's lever
  (:meth:`wheeljump.estimation.LegLoad.gravity_knee_torque`) at the stance
  (:func:`wheeljump.leg_range.stance_length`). That static torque may take at most
  :data:`KNEE_HOLD_SHARE` of the knee's torque limit: the rest is the balance's, which
  holds the leg's height against the robot's bounce as the wheels accelerate it.
- **Wheels.** Both wheels' torque, pushing the axles under the CoM, tilts the robot back
  from a lean up to ``asin(2 tau_w / (m g h))`` (``h`` the CoM's height above the axles at
  the stance). That lean must be at least :data:`LEAST_LEAN`: a landing or a push tilts a
  robot by several degrees, and wheels that cannot tilt it back from that saturate and let it
  fall (measured on the family of seed 0: of 14 robots below 10 degrees, 11 fell in the
  landing or the flight of their W-JBD jump). The robots we know hold 19-38 degrees (Upkie
  19, the paper's 28, TITA 38).
"""

from __future__ import annotations

import math

from wheeljump import kinematics, leg_range
from wheeljump.errors import InputError
from wheeljump.estimation import LegLoad
from wheeljump.robot import RobotSpec

KNEE_HOLD_SHARE = 2.0 / 3.0  # of the knee's torque limit: the most the standing weight may take
LEAST_LEAN = math.radians(10.0)  # rad, the least lean the wheels' torque must tilt the robot back from


def knee_hold_torque(spec: RobotSpec) -> float:
    """The knee torque (N·m, each knee) that carries the robot standing at its stance."""
    q_knee = kinematics.knee_angle(spec, leg_range.stance_length(spec))
    return abs(LegLoad(spec).gravity_knee_torque(q_knee))


def tipping_moment(spec: RobotSpec) -> float:
    """The weight's moment about the axles (N·m) at the stance with the robot lying flat:
    ``m g h``, ``h`` the CoM's height above the axles there."""
    return spec.total_mass * spec.gravity * kinematics.com_height(spec, leg_range.stance_length(spec))


def wheel_lean_limit(spec: RobotSpec) -> float:
    """The largest lean (rad) both wheels' torque tilts the robot back from, at its stance."""
    ratio = 2.0 * spec.actuators.wheel_torque_limit / tipping_moment(spec)
    return math.pi / 2 if ratio >= 1.0 else math.asin(ratio)


def check(spec: RobotSpec) -> RobotSpec:
    """``spec``, or a one-line :class:`InputError` when its knees cannot carry it standing
    or its wheels cannot hold it leaning (see the module docstring)."""
    hold = knee_hold_torque(spec)
    knee = spec.actuators.knee_torque_limit
    if hold > KNEE_HOLD_SHARE * knee:
        raise InputError(
            f"this robot's knees cannot carry it standing: at its {leg_range.stance_length(spec):.3f} m "
            f"stance each knee holds {hold:.3g} N·m, over {KNEE_HOLD_SHARE:.0%} of [actuators] "
            f"knee_torque_limit ({knee:g} N·m); give it >= {hold / KNEE_HOLD_SHARE:.3g} N·m, or lighten it"
        )
    lean = wheel_lean_limit(spec)
    if lean < LEAST_LEAN:
        need = 0.5 * tipping_moment(spec) * math.sin(LEAST_LEAN)
        raise InputError(
            f"this robot's wheels cannot hold it leaning: their torque tilts it back from "
            f"{math.degrees(lean):.1f} deg at most (< {math.degrees(LEAST_LEAN):.0f} deg); give "
            f"[actuators] wheel_torque_limit >= {need:.3g} N·m (now {spec.actuators.wheel_torque_limit:g})"
        )
    return spec


__all__ = ["KNEE_HOLD_SHARE", "LEAST_LEAN", "check", "knee_hold_torque", "tipping_moment", "wheel_lean_limit"]
