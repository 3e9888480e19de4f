"""Sagittal-plane leg kinematics of the serial two-link leg. Pure math, no MuJoCo.

Conventions (the MuJoCo model follows them): x forward, z up, every joint turns
about +y. A link at absolute angle ``phi`` (from straight down, positive about
+y) points along ``(-sin phi, -cos phi)`` in (x, z). The hip angle ``q_hip`` is
the thigh's angle relative to the body, the knee angle ``q_knee`` the calf's
relative to the thigh (0 = straight leg). Knees point forward: ``q_knee > 0``,
``q_hip < 0``. The paper's knee angle is ``alpha = pi - q_knee`` (pi = straight).

"Leg length" ``L`` is the hip-to-axle distance (m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wheeljump.robot import RobotSpec


def leg_length(spec: RobotSpec, q_knee: float) -> float:
    """Hip-to-axle distance (m) at knee angle ``q_knee`` (rad)."""
    l1, l2 = spec.leg.thigh_length, spec.leg.calf_length
    return math.sqrt(max(l1 * l1 + l2 * l2 + 2 * l1 * l2 * math.cos(q_knee), 0.0))


def knee_angle(spec: RobotSpec, length: float) -> float:
    """Knee angle ``q_knee`` (rad, >= 0) that gives hip-to-axle distance ``length`` (m)."""
    l1, l2 = spec.leg.thigh_length, spec.leg.calf_length
    c = (length * length - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    return math.acos(min(1.0, max(-1.0, c)))


def dlength_dknee(spec: RobotSpec, q_knee: float) -> float:
    """dL/dq_knee (m/rad): negative, bending the knee shortens the leg."""
    l1, l2 = spec.leg.thigh_length, spec.leg.calf_length
    length = leg_length(spec, q_knee)
    return -l1 * l2 * math.sin(q_knee) / max(length, 1e-9)


def leg_offset_angle(spec: RobotSpec, q_knee: float) -> float:
    """Angle (rad) from the thigh to the hip->axle line, so that ``leg angle = phi_thigh + it``."""
    l1, l2 = spec.leg.thigh_length, spec.leg.calf_length
    return math.atan2(l2 * math.sin(q_knee), l1 + l2 * math.cos(q_knee))


@dataclass(frozen=True)
class LegPoints:
    """Knee and axle positions (x, z) relative to the hip, m."""

    knee: tuple[float, float]
    axle: tuple[float, float]


def forward(spec: RobotSpec, q_hip: float, q_knee: float, pitch: float = 0.0) -> LegPoints:
    """Knee and axle relative to the hip for joint angles and body pitch (rad)."""
    l1, l2 = spec.leg.thigh_length, spec.leg.calf_length
    phi1 = pitch + q_hip
    phi2 = phi1 + q_knee
    knee = (-l1 * math.sin(phi1), -l1 * math.cos(phi1))
    axle = (knee[0] - l2 * math.sin(phi2), knee[1] - l2 * math.cos(phi2))
    return LegPoints(knee, axle)


def hip_angle_for_leg_angle(spec: RobotSpec, q_knee: float, leg_angle: float, pitch: float = 0.0) -> float:
    """Hip angle that points the hip->axle line at ``leg_angle`` (rad from down, about +y)."""
    return leg_angle - leg_offset_angle(spec, q_knee) - pitch


def com_lever(spec: RobotSpec, q_knee: float, leg_angle: float) -> float:
    """x of the whole robot's CoM minus x of the axle (m), body upright."""
    q_hip = hip_angle_for_leg_angle(spec, q_knee, leg_angle)
    pts = forward(spec, q_hip, q_knee)
    m_knee = spec.leg.knee_motor_mass
    m_total = spec.total_mass / 2  # per side
    # Per side: body/2 and thigh at the hip (x = 0), knee motor at the knee, the rest at the axle.
    com_x = (
        m_knee * pts.knee[0] + (m_total - 0.5 * spec.body.mass - spec.leg.thigh_mass - m_knee) * pts.axle[0]
    ) / m_total
    extra = rich_com_x(spec, pts)
    if extra is not None:
        com_x += extra / m_total
    return com_x - pts.axle[0]


def body_com_offset(spec: RobotSpec) -> tuple[float, float]:
    """(x, z) of the body's CoM from the hip axis (m) in the model's frame: ``[body]
    com_offset``, mirrored in x for backward knees (the model is the mirror image), or
    ``(0, size z / 2)`` when left out."""
    b = spec.body
    if b.com_offset is None:
        return 0.0, 0.5 * b.size[2]
    mirror = -1.0 if spec.leg.knee_direction == "backward" else 1.0
    return mirror * b.com_offset[0], b.com_offset[1]


def rich_com_x(spec: RobotSpec, pts: LegPoints) -> float | None:
    """Per side, the first moment in x (kg m, about the hip) the richer contract's fields add
    to the lumped one (body CoM ahead of the hips, thigh and calf CoMs along their links);
    None when the spec has none of them."""
    b, lg = spec.body, spec.leg
    if b.com_offset is None and lg.thigh_com is None and lg.calf_com is None:
        return None
    extra = 0.5 * b.mass * body_com_offset(spec)[0]
    if lg.thigh_com is not None:
        extra += lg.thigh_mass * pts.knee[0] * lg.thigh_com / lg.thigh_length
    if lg.calf_com is not None:
        s = lg.calf_com / lg.calf_length
        extra += lg.calf_mass * (pts.knee[0] + s * (pts.axle[0] - pts.knee[0]) - pts.axle[0])
    return extra


def com_height(spec: RobotSpec, length: float) -> float:
    """Height (m) of the whole robot's CoM above the axles at leg length ``length`` (m), in
    the squat-constraint posture (:func:`inverse`: body upright, CoM over the axle)."""
    post = inverse(spec, length)
    pts = forward(spec, post.q_hip, post.q_knee)
    lg = spec.leg
    # Per side: body/2 at its CoM, the thigh at the hip, the knee motor at the knee, the rest at
    # the axle; the thigh and calf masses at their CoM along the link when the spec gives it.
    body_z = -spec.hip_height_above_body_com
    thigh_z = 0.0 if lg.thigh_com is None else pts.knee[1] * lg.thigh_com / lg.thigh_length
    calf_s = 1.0 if lg.calf_com is None else lg.calf_com / lg.calf_length
    calf_z = pts.knee[1] + calf_s * (pts.axle[1] - pts.knee[1])
    rest = 0.5 * spec.total_mass - 0.5 * spec.body.mass - lg.thigh_mass - lg.knee_motor_mass - lg.calf_mass
    moment = (
        0.5 * spec.body.mass * body_z
        + lg.thigh_mass * thigh_z
        + lg.knee_motor_mass * pts.knee[1]
        + lg.calf_mass * calf_z
        + rest * pts.axle[1]
    )
    return moment / (0.5 * spec.total_mass) - pts.axle[1]


def balanced_leg_angle(spec: RobotSpec, q_knee: float) -> float:
    """Leg angle (rad) that puts the CoM right above the axle with the body upright.

    The paper's squat constraints: body upright, CoM over the wheel axles. The
    knee motors sit forward of the hip->axle line, so the axle moves slightly
    forward of the hip. Solved by secant iteration (the lever is near-linear).
    """
    a0, a1 = 0.0, 0.05
    f0, f1 = com_lever(spec, q_knee, a0), com_lever(spec, q_knee, a1)
    for _ in range(30):
        if abs(f1 - f0) < 1e-15:
            break
        a0, a1, f0 = a1, a1 - f1 * (a1 - a0) / (f1 - f0), f1
        f1 = com_lever(spec, q_knee, a1)
        if abs(f1) < 1e-12:
            break
    return a1


@dataclass(frozen=True)
class Posture:
    """Joint targets for a leg length with the squat constraints met."""

    length: float  # m
    q_hip: float  # rad
    q_knee: float  # rad
    leg_angle: float  # rad


def inverse(spec: RobotSpec, length: float) -> Posture:
    """Hip and knee angles for leg length ``length`` (m), body upright, CoM over the axle."""
    q_knee = knee_angle(spec, length)
    leg_angle = balanced_leg_angle(spec, q_knee)
    q_hip = hip_angle_for_leg_angle(spec, q_knee, leg_angle)
    return Posture(length, q_hip, q_knee, leg_angle)


MIN_JERK_PEAK = 1.875  # steepest slope of the minimum-jerk blend, in height per duration


def min_jerk(s: float) -> float:
    """Minimum-jerk blend 0 -> 1 for s in [0, 1]: zero speed and acceleration at both ends."""
    if s <= 0.0:
        return 0.0
    if s >= 1.0:
        return 1.0
    return float(min_jerk_curve(s))


def min_jerk_curve(s: float | np.ndarray) -> float | np.ndarray:
    """The minimum-jerk polynomial ``10 s^3 - 15 s^4 + 6 s^5`` (a float or a numpy array
    of ``s`` already within [0, 1])."""
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


def min_jerk_rate(s: float) -> float:
    """d/ds of :func:`min_jerk`."""
    if s <= 0.0 or s >= 1.0:
        return 0.0
    return 30.0 * s * s * (1.0 - s) ** 2


def quintic(x0: float, v0: float, x1: float, duration: float, t: float) -> tuple[float, float]:
    """Quintic from (x0, v0, zero acceleration) to (x1, at rest) over ``duration``: (x, x')."""
    if t <= 0.0:
        return x0, v0
    if t >= duration:
        return x1, 0.0
    T, h = duration, x1 - x0
    a3 = (20 * h - 12 * v0 * T) / (2 * T**3)
    a4 = (-30 * h + 16 * v0 * T) / (2 * T**4)
    a5 = (12 * h - 6 * v0 * T) / (2 * T**5)
    x = x0 + v0 * t + t**3 * (a3 + t * (a4 + t * a5))
    v = v0 + t * t * (3 * a3 + t * (4 * a4 + t * 5 * a5))
    return x, v


def quintic_accel(x0: float, v0: float, x1: float, duration: float, t: float) -> float:
    """x'' of :func:`quintic` (m/s^2 for lengths in m)."""
    if t <= 0.0 or t >= duration:
        return 0.0
    T, h = duration, x1 - x0
    a3 = (20 * h - 12 * v0 * T) / (2 * T**3)
    a4 = (-30 * h + 16 * v0 * T) / (2 * T**4)
    a5 = (12 * h - 6 * v0 * T) / (2 * T**5)
    return t * (6 * a3 + t * (12 * a4 + t * 20 * a5))


def least_jerk_knots(delta: float, v1: float, duration: float) -> tuple[float, float, float]:
    """The accelerations (m/s^2) at a quarter, half and three quarters of ``duration`` (s) of
    the move by ``delta`` (m) from rest to ``v1`` (m/s), both ends without acceleration, whose
    acceleration is linear between them (and zero at both ends) and whose steepest jerk is
    least: the jerk-limited move (for a move from rest to rest, the bang-bang jerk of 32
    ``delta`` / ``duration``^3 at most, against a quintic's 60).

    With h the quarter and knots a1, a2, a3: the speed gained is ``h (a1 + a2 + a3)`` and
    the distance ``h^2 (3 a1 + 2 a2 + a3)``; a2 is searched (the steepest jerk is convex in it).
    """
    h = duration / 4.0
    p = delta / (h * h) - v1 / h  # = 2 a1 + a2
    q = v1 / h  # = a1 + a2 + a3

    def knots(a2: float) -> tuple[float, float, float]:
        a1 = 0.5 * (p - a2)
        return a1, a2, q - a1 - a2

    def steepest(a2: float) -> float:
        a1, a2, a3 = knots(a2)
        return max(abs(a1), abs(a2 - a1), abs(a3 - a2), abs(a3))

    lo, hi = -4.0 * (abs(p) + abs(q)) - 1.0, 4.0 * (abs(p) + abs(q)) + 1.0
    golden = 0.5 * (math.sqrt(5.0) - 1.0)
    for _ in range(80):  # golden-section search of a convex function
        m1, m2 = hi - golden * (hi - lo), lo + golden * (hi - lo)
        if steepest(m1) <= steepest(m2):
            hi = m2
        else:
            lo = m1
    return knots(0.5 * (lo + hi))


def least_jerk_profile(
    x0: float, delta: float, v1: float, duration: float, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x, x', x'') at the times ``t`` (s from the start, clipped to the move) of the move of
    :func:`least_jerk_knots` from ``x0`` (m)."""
    h = duration / 4.0
    acc = (0.0, *least_jerk_knots(delta, v1, duration), 0.0)
    u = np.clip(np.asarray(t, dtype=float), 0.0, duration)
    k = np.minimum((u / h).astype(int), 3)  # segment
    s = u - k * h  # s into it
    # speed and position at the knots (the acceleration linear on each quarter)
    v_k, x_k = [0.0], [x0]
    for i in range(4):
        a0, a1 = acc[i], acc[i + 1]
        x_k.append(x_k[-1] + v_k[-1] * h + h * h * (a0 / 3.0 + a1 / 6.0))
        v_k.append(v_k[-1] + 0.5 * h * (a0 + a1))
    a_lo, a_hi = np.array(acc[:4])[k], np.array(acc[1:])[k]
    slope = (a_hi - a_lo) / h
    a = a_lo + slope * s
    v = np.array(v_k[:4])[k] + a_lo * s + 0.5 * slope * s * s
    x = np.array(x_k[:4])[k] + np.array(v_k[:4])[k] * s + 0.5 * a_lo * s * s + slope * s**3 / 6.0
    return x, v, a


@dataclass(frozen=True)
class Tuck:
    """The flight tuck of the leg length: brake, then tuck; continuous in length, rate and
    acceleration, and never longer than ``reach``.

    1. *Brake*: from the lift-off length ``start`` (m) and extension rate ``start_rate``
       (m/s, >= 0) to rest, symmetric so it never overshoots, over ``brake_time`` (s) or
       less if the leg would otherwise pass ``reach`` (m).
    2. *Tuck*: minimum jerk from there to ``end`` (m) over ``duration`` (s).
    """

    start: float
    start_rate: float
    end: float
    duration: float
    reach: float
    brake_time: float
    t0: float = 0.0  # s, lift-off time

    @property
    def brake(self) -> tuple[float, float]:
        """(length at rest after braking m, braking time s)."""
        v = max(self.start_rate, 0.0)
        if v <= 0.0:
            return self.start, 0.0
        stop = min(self.start + 0.5 * v * self.brake_time, max(self.reach, self.start))
        return stop, 2.0 * (stop - self.start) / v

    @property
    def end_time(self) -> float:
        return self.t0 + self.brake[1] + self.duration

    def tuck_lengths(self, times: np.ndarray) -> np.ndarray:
        """Leg lengths (m) at ``times`` (s) from the brake's end on (the tuck phase and after)."""
        stop, t_b = self.brake
        if self.duration <= 0:
            return np.full_like(times, self.end)
        s = np.clip((times - self.t0 - t_b) / self.duration, 0.0, 1.0)
        return stop + (self.end - stop) * np.asarray(min_jerk_curve(s))

    def at(self, t: float) -> tuple[float, float, float]:
        """(length m, rate m/s, acceleration m/s^2) at time ``t`` (s)."""
        stop, t_b = self.brake
        u = t - self.t0
        if u < t_b:
            x, v = quintic(self.start, max(self.start_rate, 0.0), stop, t_b, u)
            return x, v, quintic_accel(self.start, max(self.start_rate, 0.0), stop, t_b, u)
        u -= t_b
        if u >= self.duration:
            return self.end, 0.0, 0.0
        s, h = u / self.duration, self.end - stop
        rate = h * min_jerk_rate(s) / self.duration
        acc = h * 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / self.duration**2
        return stop + h * min_jerk(s), rate, acc
