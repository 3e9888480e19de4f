"""The legs' shape near the ground: how high the collision envelope of the thigh and the calf
is above the floor in a posture, with the tyres on the floor. Pure math, no MuJoCo.

A spec's ``[leg] thigh_envelope`` and ``calf_envelope`` are sphere-swept point sets in each
link's sagittal plane (:class:`wheeljump.robot.Leg`): a point ``[along, forward, radius]``
lies ``along`` from the link's proximal joint towards its distal one and ``forward`` across
it. The model's frame is the spec's for knees forward and its mirror image for knees
backward (:mod:`wheeljump.kinematics`), so there ``forward`` changes sign.

With the tyres on a flat floor, the axle is a wheel radius above it; a point's surface is
``radius`` below its centre. :func:`floor_clearance` gives the lowest surface's height above
the floor (negative: that part reaches below the tyres' bottom and the robot stands on it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wheeljump import kinematics
from wheeljump.robot import RobotSpec

LINKS = ("thigh", "calf")  # the leg's links that carry an envelope, hip side first


@dataclass(frozen=True)
class Clearance:
    """The lowest point of the legs' envelope in a posture."""

    height: float  # m, its surface above the floor (inf: no envelope; negative: below the tyres)
    link: str | None  # "thigh" or "calf"; None: no envelope
    point: int = -1  # its index in that link's envelope


NO_ENVELOPE = Clearance(math.inf, None)


def has_envelope(spec: RobotSpec) -> bool:
    """Whether the spec gives a collision envelope for any link of the leg."""
    return bool(spec.leg.thigh_envelope or spec.leg.calf_envelope)


def model_points(spec: RobotSpec, link: str) -> np.ndarray:
    """The envelope of ``link`` (one of :data:`LINKS`) in the model's frame: an (n, 3) array of
    [along, forward, radius] (m), ``forward`` mirrored for a backward-knee robot."""
    if link not in LINKS:
        raise ValueError(f"link must be one of {', '.join(LINKS)}, got {link!r}")
    points = np.array(getattr(spec.leg, f"{link}_envelope"), dtype=float).reshape(-1, 3)
    if spec.leg.knee_direction == "backward":
        points[:, 1] *= -1.0
    return points


def _placed(pts: kinematics.LegPoints, link: str, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(x, z) in m, from the hip, of a link's envelope points (``[along, forward, radius]``
    rows) with the leg at ``pts``: along the link from its proximal joint, and forward across
    it, ``(-dz, dx)``, the +x axis when the link hangs straight down."""
    (x0, z0), (x1, z1) = {"thigh": ((0.0, 0.0), pts.knee), "calf": (pts.knee, pts.axle)}[link]
    length = math.hypot(x1 - x0, z1 - z0)
    dx, dz = (x1 - x0) / length, (z1 - z0) / length  # along the link
    return x0 + points[:, 0] * dx - points[:, 1] * dz, z0 + points[:, 0] * dz + points[:, 1] * dx


def clearance_at(
    spec: RobotSpec, q_hip: float, q_knee: float, pitch: float = 0.0, links: tuple[str, ...] = LINKS
) -> Clearance:
    """The lowest envelope point of ``links`` at joint angles ``q_hip``, ``q_knee`` and body
    pitch ``pitch`` (rad, the model's frame), the tyres on the floor."""
    if not has_envelope(spec):
        return NO_ENVELOPE
    pts = kinematics.forward(spec, q_hip, q_knee, pitch)
    axle_height = spec.wheel.radius  # m above the floor
    best = NO_ENVELOPE
    for link in links:
        points = model_points(spec, link)
        if len(points) == 0:
            continue
        _, z = _placed(pts, link, points)
        heights = axle_height + (z - pts.axle[1]) - points[:, 2]
        i = int(np.argmin(heights))
        if float(heights[i]) < best.height:
            best = Clearance(float(heights[i]), link, i)
    return best


def lowest_over_pitch(
    spec: RobotSpec, q_hip: float, q_knee: float, max_pitch: float, links: tuple[str, ...] = LINKS
) -> float:
    """The lowest height (m) the envelope of ``links`` reaches at joint angles ``q_hip``,
    ``q_knee`` over every body pitch within ``±max_pitch`` (rad), the tyres on the floor: a
    point at ``rho`` from the axle sweeps ``rho cos`` about it, so its lowest is at an end of
    the range or, where the range holds it, straight below the axle. inf: no envelope."""
    if not has_envelope(spec):
        return math.inf
    pts = kinematics.forward(spec, q_hip, q_knee)
    lowest = math.inf
    for link in links:
        points = model_points(spec, link)
        if len(points) == 0:
            continue
        # each point from the axle at pitch 0, then turned by a pitch p: z = -x sin p + z cos p
        x, z = _placed(pts, link, points)
        rx, rz = x - pts.axle[0], z - pts.axle[1]
        ends = np.minimum(
            -rx * math.sin(max_pitch) + rz * math.cos(max_pitch),
            rx * math.sin(max_pitch) + rz * math.cos(max_pitch),
        )
        below = np.pi - np.arctan2(rx, rz)  # rad, the pitch that puts the point under the axle
        below = (below + np.pi) % (2.0 * np.pi) - np.pi
        z = np.where(np.abs(below) <= max_pitch, -np.hypot(rx, rz), ends)
        lowest = min(lowest, float(np.min(spec.wheel.radius + z - points[:, 2])))
    return lowest


def floor_clearance(
    spec: RobotSpec, length: float, pitch: float = 0.0, links: tuple[str, ...] = LINKS
) -> Clearance:
    """The lowest envelope point in the controller's posture at leg length ``length`` (m):
    body upright, CoM over the axle (:func:`wheeljump.kinematics.inverse`), the whole robot
    then pitched by ``pitch`` (rad) about the axle, the tyres on the floor."""
    post = kinematics.inverse(spec, length)
    return clearance_at(spec, post.q_hip, post.q_knee, pitch, links)


__all__ = [
    "LINKS",
    "NO_ENVELOPE",
    "Clearance",
    "clearance_at",
    "floor_clearance",
    "has_envelope",
    "model_points",
]
