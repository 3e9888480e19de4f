"""The legs a robot can use, from its leg range and joint stops: its stroke and its stance.

No MuJoCo. The **stroke** runs from ``min_length`` (the shortest collision-free leg) to the
longest leg the robot can hold upright: the straight leg, or the knee's straight stop where
the spec states one. It keeps only the legs whose squat posture (body upright, CoM over the
axle; :func:`wheeljump.kinematics.inverse`) keeps the hips :data:`HIP_STOP_MARGIN` inside
their stops and the legs' collision envelope (:mod:`wheeljump.envelope`)
:data:`FLOOR_CLEARANCE` above the floor at any body pitch within :data:`STROKE_PITCH`: its
shortest leg is the first such sample (refined to :data:`EDGE_TOLERANCE`), its longest the
last sample of the run from there. The robot **stands** at
:data:`STANCE_SHARE` of its stroke, which leaves the lower part for the squat and the upper
part for the push; its default take-off posture (the velocity baseline's, BOTP's warm start)
is halfway between the shortest leg and the stance.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from wheeljump import envelope, kinematics
from wheeljump.robot import RobotSpec

STANCE_SHARE = 0.2 / 0.34  # of the stroke: the default robot's 0.30 m stance on its 0.10-0.44 m legs
SQUAT_SHARE = 0.5 * STANCE_SHARE  # of the stroke: the default take-off posture (0.20 m there)
POSTURE_SAMPLES = 81  # leg lengths at which the hip stops and the envelope are checked
# rad: the hips keep this much travel to their stops in every stroke posture; the balance
# law turns the hips to hold the body's pitch, and a hip on its stop has no authority left
HIP_STOP_MARGIN = 0.05
# m: the envelope's lowest point stays this far above the floor. The tyre sinks into the
# floor's soft contact and a simulator's tyre is a hull reaching below its radius (PyBullet's
# Upkie tyre: 1.0 mm), and a URDF box is simulated within 0.4 mm of its corners (PyBullet)
FLOOR_CLEARANCE = 0.003
# rad: the body pitch, either way, at which the clearance must hold: what the stance leans
# under a push (0.054 rad under bench/sim_to_sim.py's 0.7 N·s on Upkie in MuJoCo)
STROKE_PITCH = 0.05
EDGE_TOLERANCE = 1e-6  # m, the bisection of a stroke end the envelope or a hip stop sets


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


HIP_STOP = "hip stop"
PARTS = (HIP_STOP, "thigh envelope", "calf envelope")  # what may rule a leg length out


def _rules_out(spec: RobotSpec, length: float, part: str) -> bool:
    """Whether ``part`` (one of :data:`PARTS`) rules out the leg ``length`` (m)."""
    post = kinematics.inverse(spec, length)
    if part == HIP_STOP:
        hip = model_hip_range(spec)
        return hip is not None and not hip[0] + HIP_STOP_MARGIN <= post.q_hip <= hip[1] - HIP_STOP_MARGIN
    link = part.split()[0]
    if not getattr(spec.leg, f"{link}_envelope"):
        return False
    return envelope.lowest_over_pitch(spec, post.q_hip, post.q_knee, STROKE_PITCH, (link,)) < FLOOR_CLEARANCE


def blocked_by(spec: RobotSpec, length: float) -> str | None:
    """The first of :data:`PARTS` that rules out the leg ``length`` (m) from the stroke, or
    None: its squat posture brings a hip within :data:`HIP_STOP_MARGIN` of its stop, or that
    link's envelope within :data:`FLOOR_CLEARANCE` of the floor at a pitch within
    :data:`STROKE_PITCH`."""
    return next((part for part in PARTS if _rules_out(spec, length, part)), None)


def _edge(spec: RobotSpec, blocked: float, usable: float, part: str | None = None) -> float:
    """The leg (m) between ``blocked`` and ``usable`` where ``part`` (any part: None) stops
    ruling the leg out, by bisection, on the usable side within :data:`EDGE_TOLERANCE`."""
    while abs(usable - blocked) > EDGE_TOLERANCE:
        mid = 0.5 * (blocked + usable)
        if blocked_by(spec, mid) is not None if part is None else _rules_out(spec, mid, part):
            blocked = mid
        else:
            usable = mid
    return usable


def _samples(spec: RobotSpec) -> list[float]:
    lo, hi = spec.leg.min_length, knee_allowed_longest(spec)
    return [float(x) for x in np.linspace(lo, hi, POSTURE_SAMPLES)]


def _checked(spec: RobotSpec) -> bool:
    return model_hip_range(spec) is not None or envelope.has_envelope(spec)


@lru_cache(maxsize=256)
def stroke(spec: RobotSpec) -> tuple[float, float]:
    """(shortest, longest) leg (m) the robot can hold with its body upright: from
    ``min_length`` up to the knee's longest (:func:`knee_allowed_longest`), the legs
    :func:`blocked_by` rules out left out: from the first usable leg (its edge bisected)
    to the last usable sample above it."""
    lo, hi = spec.leg.min_length, knee_allowed_longest(spec)
    if not _checked(spec) or hi <= lo:
        return lo, hi
    xs = _samples(spec)
    usable = [blocked_by(spec, x) is None for x in xs]
    if not any(usable):
        return lo, lo
    first = usable.index(True)
    shortest = xs[0] if first == 0 else _edge(spec, xs[first - 1], xs[first])
    longest = xs[first]
    for x, ok in zip(xs[first:], usable[first:], strict=True):
        if not ok:
            break
        longest = x
    return shortest, longest


@dataclass(frozen=True)
class Cut:
    """A run of leg lengths one part rules out of the stroke."""

    part: str  # one of PARTS
    shortest: float  # m, the run's shortest leg
    longest: float  # m, its longest

    def describe(self) -> str:
        return f"{self.part} {self.shortest:.3f}-{self.longest:.3f} m"


@lru_cache(maxsize=256)
def cuts(spec: RobotSpec) -> tuple[Cut, ...]:
    """Each part's runs of ruled-out legs within ``min_length`` .. the knee's longest (a run's
    inner ends bisected), by part (:data:`PARTS` order), shortest first; parts overlap."""
    if not _checked(spec):
        return ()
    xs = _samples(spec)
    out: list[Cut] = []
    for part in PARTS:
        out_of = [_rules_out(spec, x, part) for x in xs]
        i = 0
        while i < len(xs):
            if not out_of[i]:
                i += 1
                continue
            j = i
            while j + 1 < len(xs) and out_of[j + 1]:
                j += 1
            start = xs[i] if i == 0 else _edge(spec, xs[i], xs[i - 1], part)
            end = xs[j] if j == len(xs) - 1 else _edge(spec, xs[j], xs[j + 1], part)
            out.append(Cut(part, start, end))
            i = j + 1
    return tuple(out)


def stroke_note(spec: RobotSpec) -> str | None:
    """One line on what cuts the stroke (which part, which legs), or None when nothing does."""
    found = cuts(spec)
    if not found:
        return None
    lo, hi = stroke(spec)
    floor = f"within {1000 * FLOOR_CLEARANCE:g} mm of the floor at ±{STROKE_PITCH:g} rad pitch"
    reasons = {
        HIP_STOP: f"within {HIP_STOP_MARGIN:g} rad of a stop",
        "thigh envelope": floor,
        "calf envelope": floor,
    }
    parts = "; ".join(f"{c.describe()} ({reasons[c.part]})" for c in found)
    return f"stroke {lo:.3f}-{hi:.3f} m, cut by: {parts}"


def shortest_leg(spec: RobotSpec) -> float:
    """The stroke's shortest leg (m): the deepest squat, tuck and landing a plan may use."""
    return stroke(spec)[0]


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
    "EDGE_TOLERANCE",
    "FLOOR_CLEARANCE",
    "HIP_STOP",
    "HIP_STOP_MARGIN",
    "PARTS",
    "POSTURE_SAMPLES",
    "STROKE_PITCH",
    "Cut",
    "SQUAT_SHARE",
    "STANCE_SHARE",
    "at_share",
    "blocked_by",
    "cuts",
    "knee_allowed_longest",
    "model_hip_range",
    "squat_length",
    "shortest_leg",
    "stance_length",
    "stroke",
    "stroke_note",
]
