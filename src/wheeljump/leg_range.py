"""The legs a robot can use, from its leg range and joint stops: its stroke and its stance.

No MuJoCo. The **stroke** runs from ``min_length`` (the shortest collision-free leg) to the
longest leg the robot can hold upright: the straight leg, or the knee's straight stop where
the spec states one, cut where a hip stop blocks the squat posture (body upright, CoM over
the axle; :func:`wheeljump.kinematics.inverse`). The robot **stands** at
:data:`STANCE_SHARE` of its stroke, which leaves the lower part for the squat and the upper
part for the push; its default take-off posture (the velocity baseline's, BOTP's warm start)
is halfway between the shortest leg and the stance.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from wheeljump import kinematics
from wheeljump.robot import RobotSpec

STANCE_SHARE = 0.2 / 0.34  # of the stroke: the default robot's 0.30 m stance on its 0.10-0.44 m legs
SQUAT_SHARE = 0.5 * STANCE_SHARE  # of the stroke: the default take-off posture (0.20 m there)
POSTURE_SAMPLES = 81  # leg lengths at which the hip stops are checked


def model_hip_range(spec: RobotSpec) -> tuple[float, float] | None:
    """The hip stops in the model's frame (knees forward): a backward robot's, mirrored."""
    r = spec.leg.hip_range
    if r is None or spec.leg.knee_direction == "forward":
        return r
    return -r[1], -r[0]


def knee_allowed_longest(spec: RobotSpec) -> float:
    """The longest hip-to-axle distance (m) the knee allows: the straight leg, or the leg at
    the knee's straight stop where the spec states one."""
    if spec.leg.knee_range is None:
        return spec.max_length
    return kinematics.leg_length(spec, spec.leg.knee_range[0])


@lru_cache(maxsize=256)
def stroke(spec: RobotSpec) -> tuple[float, float]:
    """(shortest, longest) leg (m) the robot can hold with its body upright: from
    ``min_length`` up to the knee's longest (:func:`knee_allowed_longest`), ended below the
    first leg whose squat posture a hip stop blocks."""
    lo, hi = spec.leg.min_length, knee_allowed_longest(spec)
    hip = model_hip_range(spec)
    if hip is None or hi <= lo:
        return lo, hi
    longest = lo
    for x in np.linspace(lo, hi, POSTURE_SAMPLES):
        if not hip[0] <= kinematics.inverse(spec, float(x)).q_hip <= hip[1]:
            break
        longest = float(x)
    return lo, longest


def at_share(spec: RobotSpec, share: float) -> float:
    """The leg (m) at ``share`` of the stroke above its shortest leg."""
    lo, hi = stroke(spec)
    return lo + share * (hi - lo)


def stance_length(spec: RobotSpec) -> float:
    """The leg (m) the robot stands at: :data:`STANCE_SHARE` of its stroke."""
    return at_share(spec, STANCE_SHARE)


def squat_length(spec: RobotSpec) -> float:
    """The default take-off posture (m): :data:`SQUAT_SHARE` of the stroke."""
    return at_share(spec, SQUAT_SHARE)


__all__ = [
    "POSTURE_SAMPLES",
    "SQUAT_SHARE",
    "STANCE_SHARE",
    "at_share",
    "knee_allowed_longest",
    "model_hip_range",
    "squat_length",
    "stance_length",
    "stroke",
]
