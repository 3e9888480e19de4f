"""The balance's closed loop with the hips in it: its modes and their margin. No MuJoCo.

The balance LQR (:mod:`balance`) is designed on a rigid pendulum: the legs held at their
posture and the body fixed on them. On the robot the body sits on the hips' PD loops, a
torsion spring and damper, and a heavy body on soft hips pitches against its legs; the
LQR's pitch-rate feedback, acting through the wheels on the legs, can drive that mode
unstable. This module linearises the planar robot with that joint in it and closes the
loop with the controller's own feedback:

- coordinates ``q = (x, pitch, hip, knee)``: the axle's position (m), the body's pitch
  (rad) and the hips' and knees' deviations from the posture (rad);
- every part where the MuJoCo model puts it (:func:`parts`): the body about its CoM, the
  thighs, knee motors, calves, axle masses and the rolling wheels, both sides lumped, and
  the hip and knee drives' rotors; the mass matrix from the parts' Jacobians and the
  gravity stiffness from the potential's Hessian, both by central differences of the exact
  kinematics;
- inputs: the summed wheel torque (on the wheel's angle relative to the calf) and the
  summed hip and knee torques (on their joint angles);
- feedback: ``u = -K (x, pitch, x', pitch')`` (the continuous LQR at that leg length) and
  each hip's and knee's PD (``hip_kp``, ``hip_kd``, ``knee_kp``, ``knee_kd``) plus its
  drive's passive damping.

The drives' delay and lag, the tyres' compliance and the delay-aware balance gains are
left out: this is the continuous loop the gains are designed on, and it is pessimistic
where those add damping (TITA at its longest leg: a 14 Hz body-pitch mode at damping
-0.04 here, while in MuJoCo it stands there with a push). :func:`modes` gives the closed
loop's eigenvalues as :class:`Mode` s (frequency, damping ratio, what moves) and
:func:`margin` the least damping ratio over the margin; :data:`MIN_DAMPING` and
:data:`MIN_DECAY` are the margin the design asks of every mode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from wheeljump import balance, kinematics
from wheeljump.jump_plan import ControllerConfig
from wheeljump.robot import POINT_RADIUS, RobotSpec

MIN_DAMPING = 0.15  # least damping ratio of any closed-loop mode
MIN_DECAY = 0.3  # 1/s, least decay rate of any closed-loop mode (its real part, negated)
COORDINATES = ("roll", "body pitch", "hips", "knees")  # what moves, by the coordinate a mode moves most
_STEP = 1e-6  # rad or m, central-difference step of the Jacobians and the Hessian


@dataclass(frozen=True)
class Mode:
    """One closed-loop mode: an eigenvalue (pair) and the coordinate it moves most."""

    real: float  # 1/s, the eigenvalue's real part (negative: decays)
    frequency: float  # Hz, its imaginary part over 2 pi (0: not oscillating)
    damping: float  # damping ratio, -real / |eigenvalue| (1 for a decaying real mode)
    moves: str  # one of COORDINATES

    @property
    def stable(self) -> bool:
        return self.real < 0.0

    def describe(self) -> str:
        osc = f"{self.frequency:.2f} Hz" if self.frequency > 0 else "non-oscillating"
        return f"{self.moves} mode ({osc}, damping {self.damping:+.2f}, decay {-self.real:.2f} 1/s)"


def parts(spec: RobotSpec) -> list[tuple[float, float, float, float, str]]:
    """(mass kg, where, own pitch inertia kg m^2, frame) of every part, both sides lumped.

    ``where`` is two numbers: for the body its CoM from the hip axis (x, z m, body frame);
    for a thigh part the share of the way from the hip to the knee, for a calf part from the
    knee to the axle (then 0); for the wheels nothing (0, 0: at the axle).
    """
    lg, wh, b = spec.leg, spec.wheel, spec.body
    sphere = 0.4 * POINT_RADIUS**2  # a lumped mass is a small sphere in the MuJoCo model
    t = 0.0 if lg.thigh_com is None else lg.thigh_com / lg.thigh_length
    c = 1.0 if lg.calf_com is None else lg.calf_com / lg.calf_length
    j_thigh = lg.thigh_mass * sphere if lg.thigh_inertia is None else lg.thigh_inertia
    j_calf = lg.calf_mass * sphere if lg.calf_inertia is None else lg.calf_inertia
    bx, bz = kinematics.body_com_offset(spec)
    return [
        (b.mass, bx, bz, b.mass * (b.size[0] ** 2 + b.size[2] ** 2) / 12, "body"),
        (2 * lg.thigh_mass, t, 0.0, 2 * j_thigh, "thigh"),
        (2 * lg.knee_motor_mass, 1.0, 0.0, 2 * lg.knee_motor_mass * sphere, "thigh"),
        (2 * lg.calf_mass, c, 0.0, 2 * j_calf, "calf"),
        (2 * wh.axle_mass, 1.0, 0.0, 2 * wh.axle_mass * sphere, "calf"),
        (2 * wh.mass, 0.0, 0.0, 2 * balance.wheel_spin_inertia(spec), "wheel"),
    ]


def _rotate(vx: float, vz: float, angle: float) -> tuple[float, float]:
    """A body-frame vector (x forward, z up) in the world, the body pitched by ``angle``."""
    c, s = math.cos(angle), math.sin(angle)
    return vx * c + vz * s, -vx * s + vz * c


def _parts(spec: RobotSpec, length: float, q: np.ndarray) -> list[tuple[float, float, float, float, float]]:
    """(mass kg, x m, z m, own pitch inertia kg m^2, angle rad) of every part at ``q``."""
    post = kinematics.inverse(spec, length)
    x, pitch, hip, knee = (float(v) for v in q)
    pts = kinematics.forward(spec, post.q_hip + hip, post.q_knee + knee, pitch)
    r = spec.wheel.radius
    hip_x, hip_z = x - pts.axle[0], r - pts.axle[1]  # the axle on the ground at x
    thigh_angle = pitch + post.q_hip + hip
    calf_angle = thigh_angle + post.q_knee + knee
    out = []
    for mass, px, pz, inertia, frame in parts(spec):
        if frame == "body":
            bx, bz = _rotate(px, pz, pitch)
            out.append((mass, hip_x + bx, hip_z + bz, inertia, pitch))
        elif frame == "thigh":  # px: the share of the way from the hip to the knee
            out.append((mass, hip_x + px * pts.knee[0], hip_z + px * pts.knee[1], inertia, thigh_angle))
        elif frame == "calf":  # px: the share of the way from the knee to the axle
            kx, kz = hip_x + pts.knee[0], hip_z + pts.knee[1]
            out.append((mass, kx + px * (x - kx), kz + px * (r - kz), inertia, calf_angle))
        else:  # the wheels: at the axle, turning with the roll
            out.append((mass, x, r, inertia, x / r))
    return out


def open_loop(spec: RobotSpec, length: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mass matrix, gravity stiffness, input matrix) of the planar robot at leg length
    ``length`` (m), about its balanced posture: ``M q'' + K q = B (u_wheels, tau_hips)``."""
    n = len(COORDINATES)
    q0 = np.zeros(n)
    base = _parts(spec, length, q0)
    jac = np.zeros((len(base), 3, n))  # per part: d(x, z, angle)/dq
    for j in range(n):
        dq = np.zeros(n)
        dq[j] = _STEP
        hi, lo = _parts(spec, length, q0 + dq), _parts(spec, length, q0 - dq)
        for i, (a, b) in enumerate(zip(hi, lo, strict=True)):
            jac[i, :, j] = [(a[k] - b[k]) / (2 * _STEP) for k in (1, 2, 4)]
    mass = np.zeros((n, n))
    for (m, _, _, inertia, _), jp in zip(base, jac, strict=True):
        mass += m * (np.outer(jp[0], jp[0]) + np.outer(jp[1], jp[1])) + inertia * np.outer(jp[2], jp[2])
    mass[2, 2] += 2 * spec.actuators.hip_armature  # the rotors turn with their joint angles
    mass[3, 3] += 2 * spec.actuators.knee_armature

    def potential(q: np.ndarray) -> float:
        return spec.gravity * sum(p[0] * p[2] for p in _parts(spec, length, q))

    h = 1e-4
    stiff = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            di, dj = np.eye(n)[i] * h, np.eye(n)[j] * h
            stiff[i, j] = (
                potential(q0 + di + dj)
                - potential(q0 + di - dj)
                - potential(q0 - di + dj)
                + potential(q0 - di - dj)
            ) / (4 * h * h)
    r = spec.wheel.radius
    # The wheel drive turns the wheel against the calf (calf angle = pitch + hip + ...); the hip
    # drive turns the hip joint.
    inputs = np.array([[1.0 / r, 0.0, 0.0], [-1.0, 0.0, 0.0], [-1.0, 1.0, 0.0], [-1.0, 0.0, 1.0]])
    return mass, stiff, inputs


def closed_loop(spec: RobotSpec, cfg: ControllerConfig, length: float) -> np.ndarray:
    """The 8x8 closed-loop matrix of ``(q, q')`` at leg length ``length`` (m)."""
    mass, stiff, inputs = open_loop(spec, length)
    k = balance.gains(spec, length, cfg.balance)[0]  # on (x, pitch, x', pitch')
    hip_kp = 2 * cfg.hip_kp  # N·m/rad, both hips
    hip_kd = 2 * (cfg.hip_kd + spec.actuators.hip_damping)  # N·m·s/rad
    knee_kp = 2 * cfg.knee_kp
    knee_kd = 2 * (cfg.knee_kd + spec.actuators.knee_damping)
    # Feedback (u, tau_hips, tau_knees) = -F_q q - F_v q'
    f_q = np.array([[k[0], k[1], 0.0, 0.0], [0.0, 0.0, hip_kp, 0.0], [0.0, 0.0, 0.0, knee_kp]])
    f_v = np.array([[k[2], k[3], 0.0, 0.0], [0.0, 0.0, hip_kd, 0.0], [0.0, 0.0, 0.0, knee_kd]])
    minv = np.linalg.inv(mass)
    n = len(COORDINATES)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -minv @ (stiff + inputs @ f_q)
    a[n:, n:] = -minv @ (inputs @ f_v)
    return a


def _mode(value: complex, vector: np.ndarray, inertia: np.ndarray) -> Mode:
    mag = abs(value)
    damping = 1.0 if mag == 0.0 else -value.real / mag
    energy = inertia * np.abs(vector[: len(COORDINATES)]) ** 2  # each coordinate's kinetic share
    moves = COORDINATES[int(np.argmax(energy))]
    return Mode(float(value.real), abs(value.imag) / (2 * math.pi), float(damping), moves)


@lru_cache(maxsize=256)
def modes(spec: RobotSpec, cfg: ControllerConfig, length: float) -> tuple[Mode, ...]:
    """The closed loop's modes at leg length ``length`` (m), least damped first (a complex
    pair once). A mode ``moves`` the coordinate that holds most of its kinetic energy (each
    coordinate's amplitude squared times its diagonal of the mass matrix)."""
    values, vectors = np.linalg.eig(closed_loop(spec, cfg, length))
    inertia = np.diag(open_loop(spec, length)[0])
    out = [_mode(v, vectors[:, i], inertia) for i, v in enumerate(values) if v.imag >= 0.0]
    return tuple(sorted(out, key=lambda m: (m.damping, m.real)))


def margin(ms: tuple[Mode, ...]) -> float:
    """The least damping ratio less :data:`MIN_DAMPING` (negative: outside the margin)."""
    return min(m.damping for m in ms) - MIN_DAMPING


def within_margin(ms: tuple[Mode, ...]) -> bool:
    """Every mode damped at least :data:`MIN_DAMPING` and decaying at least :data:`MIN_DECAY`."""
    return all(m.damping >= MIN_DAMPING and -m.real >= MIN_DECAY for m in ms)


__all__ = [
    "COORDINATES",
    "MIN_DAMPING",
    "MIN_DECAY",
    "Mode",
    "closed_loop",
    "margin",
    "modes",
    "open_loop",
    "parts",
    "within_margin",
]
