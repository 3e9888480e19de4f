"""Wheeled inverted pendulum (WIP) about upright, derived from the spec; LQR gains over leg height.

Planar model with both sides lumped: the wheel discs (mass ``m_w``, pitch
inertia ``I_w`` about the axle) roll without slip on flat ground; everything
else is one rigid "pendulum" (legs held at their posture) of mass ``m_p``,
CoM ``ell`` above the axle, pitch inertia ``I_p`` about its CoM. Generalised
coordinates ``x`` (axle position, m) and ``theta`` (pitch, rad, positive
tilts the top forward); input ``u`` = sum of both wheel motor torques (N·m),
acting on the wheels with reaction on the pendulum. Lagrange's equations,
linearised about ``theta = 0``::

    [m_p + m_w + I_w/r^2    m_p ell         ] [x'']   [      0       ]   [1/r]
    [m_p ell                I_p + m_p ell^2 ] [th''] = [m_p g ell th ] + [-1 ] u

With a drive delay of ``d`` physics steps and a torque lag (:mod:`drive`), the
balance is designed on the exact discrete model of what the drives do: the
pendulum discretised over one step (zero-order hold) with the state augmented
by the lagged torque ``tau_{k-1}`` and the ``d`` pending commands
``u_{k-d} .. u_{k-1}``, and a discrete LQR of the same weights (scaled by the
step); :func:`delay_gains`. Without delay and lag the gains are the continuous
LQR's (:func:`gains`), as before.

(The paper's printed pendulum equation has theta^2 where theta'^2 belongs;
this derivation is independent of it and checked against MuJoCo's numerical
linearisation of the full model in ``tests/test_balance.py``.)
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from wheeljump import kinematics
from wheeljump.robot import DEFAULT_ROBOT, POINT_RADIUS, RobotSpec


@dataclass(frozen=True)
class PendulumParams:
    """Lumped WIP parameters at one leg length (SI)."""

    wheel_mass: float  # kg, both wheel discs
    wheel_inertia: float  # kg m^2, both discs about the axle
    pendulum_mass: float  # kg, everything else
    com_height: float  # m, pendulum CoM above the axle (ell)
    pendulum_inertia: float  # kg m^2, about its CoM, pitch axis
    wheel_radius: float  # m
    gravity: float  # m/s^2


def _has_rich_masses(spec: RobotSpec) -> bool:
    lg = spec.leg
    rich = (lg.thigh_com, lg.thigh_inertia, lg.calf_com, lg.calf_inertia, spec.body.com_offset)
    return any(v is not None for v in rich)


def _rich_parts(spec: RobotSpec, pts: kinematics.LegPoints) -> list[tuple[float, float, float, float]]:
    """The pendulum's parts (mass, x, z from the axle, own pitch inertia; both sides) when the
    spec gives the body's CoM offset or the links' CoMs and inertias (as the model builds them)."""
    lg, wh, b = spec.leg, spec.wheel, spec.body
    ax, az = pts.axle
    sphere = 0.4 * POINT_RADIUS**2
    bx, bz = kinematics.body_com_offset(spec)
    t = 0.0 if lg.thigh_com is None else lg.thigh_com / lg.thigh_length
    c = 1.0 if lg.calf_com is None else lg.calf_com / lg.calf_length
    calf_x = pts.knee[0] + c * (ax - pts.knee[0])
    calf_z = pts.knee[1] + c * (az - pts.knee[1])
    j_thigh = lg.thigh_mass * sphere if lg.thigh_inertia is None else lg.thigh_inertia
    j_calf = lg.calf_mass * sphere if lg.calf_inertia is None else lg.calf_inertia
    return [
        (b.mass, bx - ax, bz - az, b.mass * (b.size[0] ** 2 + b.size[2] ** 2) / 12),
        (2 * lg.thigh_mass, t * pts.knee[0] - ax, t * pts.knee[1] - az, 2 * j_thigh),
        (2 * lg.knee_motor_mass, pts.knee[0] - ax, pts.knee[1] - az, 2 * lg.knee_motor_mass * sphere),
        (2 * lg.calf_mass, calf_x - ax, calf_z - az, 2 * j_calf),
        (2 * wh.axle_mass, 0.0, 0.0, 2 * wh.axle_mass * sphere),
    ]


def pendulum_params(spec: RobotSpec, length: float) -> PendulumParams:
    """Lumped WIP parameters of ``spec`` standing at leg length ``length`` (m)."""
    post = kinematics.inverse(spec, length)
    pts = kinematics.forward(spec, post.q_hip, post.q_knee)
    lg, wh, b = spec.leg, spec.wheel, spec.body
    ax, az = pts.axle
    sphere = 0.4 * POINT_RADIUS**2  # a lumped mass is a small sphere in the MuJoCo model
    # (mass, x, z relative to the axle, own pitch inertia) of every non-wheel part, both sides.
    parts = [
        (b.mass, -ax, -az + b.size[2] / 2, b.mass * (b.size[0] ** 2 + b.size[2] ** 2) / 12),
        (2 * lg.thigh_mass, -ax, -az, 2 * lg.thigh_mass * sphere),
        (2 * lg.knee_motor_mass, pts.knee[0] - ax, pts.knee[1] - az, 2 * lg.knee_motor_mass * sphere),
        (2 * (lg.calf_mass + wh.axle_mass), 0.0, 0.0, 2 * (lg.calf_mass + wh.axle_mass) * sphere),
    ]
    if _has_rich_masses(spec):
        parts = _rich_parts(spec, pts)
    m_p = sum(p[0] for p in parts)
    cx = sum(p[0] * p[1] for p in parts) / m_p
    cz = sum(p[0] * p[2] for p in parts) / m_p
    i_p = sum(p[3] + p[0] * ((p[1] - cx) ** 2 + (p[2] - cz) ** 2) for p in parts)
    m_w = 2 * wh.mass
    i_w = 2 * wheel_spin_inertia(spec)
    return PendulumParams(
        wheel_mass=m_w,
        wheel_inertia=i_w,
        pendulum_mass=m_p,
        com_height=math.hypot(cx, cz),
        pendulum_inertia=i_p,
        wheel_radius=wh.radius,
        gravity=spec.gravity,
    )


def wheel_spin_inertia(spec: RobotSpec) -> float:
    """One wheel's inertia about its axle (kg m^2): the spec's, else a uniform disc's
    (``m r^2 / 2``), plus its drive's rotor (``wheel_armature``)."""
    wh = spec.wheel
    spin = wh.mass * wh.radius**2 / 2 if wh.inertia is None else wh.inertia
    return spin + spec.actuators.wheel_armature


def linearise(p: PendulumParams) -> tuple[np.ndarray, np.ndarray]:
    """Continuous-time (A, B) for state ``[x, theta, x', theta']`` and input ``u`` (N·m)."""
    r = p.wheel_radius
    mass = np.array(
        [
            [p.pendulum_mass + p.wheel_mass + p.wheel_inertia / r**2, p.pendulum_mass * p.com_height],
            [p.pendulum_mass * p.com_height, p.pendulum_inertia + p.pendulum_mass * p.com_height**2],
        ]
    )
    minv = np.linalg.inv(mass)
    stiff = minv @ np.array([[0.0, 0.0], [0.0, p.pendulum_mass * p.gravity * p.com_height]])
    gain = minv @ np.array([1.0 / r, -1.0])
    a = np.zeros((4, 4))
    a[0, 2] = a[1, 3] = 1.0
    a[2:, :2] = stiff
    b = np.zeros((4, 1))
    b[2:, 0] = gain
    return a, b


@dataclass(frozen=True)
class BalanceConfig:
    """LQR weights (state ``[x m, theta rad, x' m/s, theta' rad/s]``, input N·m) or poles.

    The weights are the default robot's (the paper's, for which they were tuned); another
    robot gets them scaled to its size (:func:`lqr_weights`).
    """

    q_weights: tuple[float, float, float, float] = (20.0, 100.0, 5.0, 1.0)
    r_weight: float = 1.0
    method: str = "lqr"  # "lqr" or "place"
    poles: tuple[float, float, float, float] = (-3.0, -4.0, -12.0, -14.0)  # 1/s, for "place"
    yaw_frequency: float = 6.0  # rad/s, yaw hold natural frequency
    yaw_damping_ratio: float = 1.0
    # With a drive delay or lag in the spec: "augmented" (the discrete LQR on the
    # delay-augmented model), "predictor" (the continuous LQR on the state the linear model
    # predicts for when the command acts) or "none" (ignore the delay; for comparison).
    delay_compensation: str = "augmented"


def lqr_weights(spec: RobotSpec, cfg: BalanceConfig = BalanceConfig()) -> tuple[np.ndarray, float]:
    """(Q diagonal, R) of the LQR for ``spec``: ``cfg``'s weights, tuned on the default robot,
    scaled by dynamic similarity so that every robot gets the same dimensionless balance.

    In the units of a robot's size (its mass ``M``, its leg's reach ``L`` for length, the
    pendulum's time ``sqrt(L / g)`` for time and ``M g L`` for torque) the cost is the same
    as the default robot's (``M0``, ``L0``): position weights scale by ``(L0 / L)^2``, speed
    by ``L0 / L``, pitch rate by ``L / L0``, the torque's by ``(M0 L0 / (M L))^2``; pitch is
    already dimensionless. The default robot's weights are unchanged; a heavier robot is no
    longer balanced as if its torque were dearer (TITA, 27.7 kg: the slowest closed-loop
    poles go from -0.94 to -1.41 1/s, the default robot's are -1.52).
    """
    ref = DEFAULT_ROBOT  # the spec BalanceConfig's weights were tuned on
    m_ratio = ref.total_mass / spec.total_mass
    l_ratio = ref.max_length / spec.max_length  # L0 / L
    qx, qth, qv, qw = cfg.q_weights
    q = np.array([qx * l_ratio**2, qth, qv * l_ratio, qw / l_ratio])
    return q, cfg.r_weight * (m_ratio * l_ratio) ** 2


def gains(spec: RobotSpec, length: float, cfg: BalanceConfig = BalanceConfig()) -> np.ndarray:
    """State-feedback gain K (1x4), ``u = -K (x - x_ref)``, at leg length ``length`` (m)."""
    import control  # python-control (and SciPy's signal and stats) load in ~1 s: only here

    a, b = linearise(pendulum_params(spec, length))
    if cfg.method == "lqr":
        q, r = lqr_weights(spec, cfg)
        k, _, _ = control.lqr(a, b, np.diag(q), np.array([[r]]))
    elif cfg.method == "place":
        k = control.place(a, b, list(cfg.poles))
    else:
        raise ValueError(f"balance method must be 'lqr' or 'place', got {cfg.method!r}")
    return np.asarray(k, dtype=float).reshape(1, 4)


def yaw_gains(spec: RobotSpec, cfg: BalanceConfig = BalanceConfig()) -> tuple[float, float]:
    """(kp N·m/rad, kd N·m·s/rad) of the differential wheel torque that holds the heading.

    Differential torque ``d`` on each wheel (right +d, left -d) turns the robot with
    yaw torque ``d * hip_spacing / r``. The effective yaw inertia counts the body
    box, the lumped leg masses at half the hip spacing and the wheels' rolling inertia.
    """
    b, lg, wh = spec.body, spec.leg, spec.wheel
    half = lg.hip_spacing / 2
    side_mass = lg.thigh_mass + lg.knee_motor_mass + lg.calf_mass + wh.axle_mass
    inertia = (
        b.mass * (b.size[0] ** 2 + b.size[1] ** 2) / 12
        + 2 * side_mass * half**2
        + 2 * (wh.mass + wh.mass / 2) * half**2
    )
    w = cfg.yaw_frequency
    scale = wh.radius / lg.hip_spacing
    return inertia * w * w * scale, 2 * cfg.yaw_damping_ratio * inertia * w * scale


@dataclass(frozen=True)
class LengthTable:
    """Rows of numbers (gains, a discrete model, feedforward terms) tabulated over leg
    length (m), linearly interpolated, held at the ends (pure Python, fast)."""

    lengths: tuple[float, ...]  # m, increasing
    table: tuple[tuple[float, ...], ...]  # one row per length

    def at(self, length: float) -> tuple[float, ...]:
        """The row at leg length ``length`` (m)."""
        ls = self.lengths
        if length <= ls[0]:
            return self.table[0]
        if length >= ls[-1]:
            return self.table[-1]
        i = bisect.bisect_right(ls, length)
        s = (length - ls[i - 1]) / (ls[i] - ls[i - 1])
        return tuple(a + s * (b - a) for a, b in zip(self.table[i - 1], self.table[i], strict=True))


def _tabulate(spec: RobotSpec, row: Callable[[float], Iterable[float]], n: int = 12) -> LengthTable:
    """``row(length)`` at ``n`` leg lengths from the tuck length to 99 % of the reach."""
    lo, hi = spec.leg.min_length, 0.99 * spec.max_length
    lengths = tuple(lo + (hi - lo) * i / (n - 1) for i in range(n))
    return LengthTable(lengths, tuple(tuple(float(v) for v in row(length)) for length in lengths))


def discretise(a: np.ndarray, b: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation of ``x' = a x + b u`` over ``dt`` s."""
    from scipy.linalg import expm

    n, m = a.shape[0], b.shape[1]
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = a * dt, b * dt
    e = expm(block)
    return e[:n, :n], e[:n, n:]


def delay_model(
    a: np.ndarray, b: np.ndarray, dt: float, delay_steps: int, alpha: float
) -> tuple[np.ndarray, np.ndarray]:
    """Discrete (A, B) of the plant behind the drives, state ``[x (4), tau_{k-1} (if a lag),
    u_{k-d} .. u_{k-1}]``, input the command ``u_k`` (N·m).

    The drive applies ``tau_k = tau_{k-1} + alpha (c_k - tau_{k-1})`` over step ``k``,
    ``c_k = u_{k-d}`` the command of ``d`` steps ago; ``alpha`` = 1 means no lag.
    """
    ad, bd = discretise(a, b, dt)
    lag, d = alpha != 1.0, delay_steps
    n = 4 + int(lag) + d
    tau_z, tau_u = np.zeros(n), 0.0  # tau_k = tau_z . z_k + tau_u u_k
    if lag:
        tau_z[4] = 1.0 - alpha
    if d:
        tau_z[4 + int(lag)] += alpha
    else:
        tau_u = alpha
    aa, ba = np.zeros((n, n)), np.zeros((n, 1))
    aa[:4, :4] = ad
    aa[:4, :] += bd @ tau_z[None, :]
    ba[:4, 0] = bd[:, 0] * tau_u
    if lag:
        aa[4, :], ba[4, 0] = tau_z, tau_u
    first = 4 + int(lag)
    for j in range(d - 1):
        aa[first + j, first + j + 1] = 1.0
    if d:
        ba[first + d - 1, 0] = 1.0
    return aa, ba


def delay_gains(
    spec: RobotSpec, length: float, delay_steps: int, alpha: float, cfg: BalanceConfig = BalanceConfig()
) -> np.ndarray:
    """Discrete LQR gain (1 x n) on :func:`delay_model`'s state, ``u_k = -K z_k``."""
    from scipy.linalg import solve_discrete_are

    dt = spec.sim.timestep
    a, b = linearise(pendulum_params(spec, length))
    aa, ba = delay_model(a, b, dt, delay_steps, alpha)
    n = aa.shape[0]
    weights, r_weight = lqr_weights(spec, cfg)
    q = np.zeros((n, n))
    q[:4, :4] = np.diag(weights) * dt
    r = np.array([[r_weight * dt]])
    p = solve_discrete_are(aa, ba, q, r)
    return np.linalg.solve(r + ba.T @ p @ ba, ba.T @ p @ aa)


@lru_cache(maxsize=32)
def delay_schedule(
    spec: RobotSpec, delay_steps: int, alpha: float, cfg: BalanceConfig = BalanceConfig(), n: int = 12
) -> LengthTable:
    """:func:`delay_gains` (a row of ``n`` state gains) over leg length."""
    return _tabulate(spec, lambda length: delay_gains(spec, length, delay_steps, alpha, cfg)[0], n)


def _discrete_model(spec: RobotSpec, length: float) -> tuple[float, ...]:
    """The one-step discrete model at ``length`` (m): A (4x4, row-major), then B (4x1)."""
    ad, bd = discretise(*linearise(pendulum_params(spec, length)), spec.sim.timestep)
    return (*ad.ravel(), *bd.ravel())


@lru_cache(maxsize=32)
def model_schedule(spec: RobotSpec, n: int = 12) -> LengthTable:
    """:func:`discretise`'d pendulum over leg length (the predictor's model): rows of 16
    entries of A, then 4 of B."""
    return _tabulate(spec, lambda length: _discrete_model(spec, length), n)


def predict(
    model: tuple[float, ...], x: list[float], torque: float, pending: list[float], alpha: float
) -> list[float]:
    """The state ``[x, theta, x', theta']`` after the ``pending`` commands (N·m, oldest first)
    have acted, from the state ``x`` now and the drives' last torque ``torque`` (N·m);
    ``model`` is one :func:`model_schedule` row, ``alpha`` the lag factor (1: none)."""
    a, b = model[:16], model[16:]
    for c in pending:
        torque += alpha * (c - torque)
        x = [
            a[4 * i] * x[0] + a[4 * i + 1] * x[1] + a[4 * i + 2] * x[2] + a[4 * i + 3] * x[3] + b[i] * torque
            for i in range(4)
        ]
    return x


@lru_cache(maxsize=32)
def schedule(spec: RobotSpec, cfg: BalanceConfig = BalanceConfig(), n: int = 12) -> LengthTable:
    """:func:`gains` (rows of 4) over leg length."""
    return _tabulate(spec, lambda length: gains(spec, length, cfg)[0], n)


@dataclass(frozen=True)
class Feedforward:
    """The WIP's motion along a smooth path of its *flat output* ``y = x + k theta`` (m).

    Any ``y(t)`` with four derivatives is followed exactly by the linear model with
    ``theta = lean * y''``, ``x = y - k theta`` and ``u = accel_torque * y'' +
    snap_torque * y''''``. From :func:`linearise`'s rows: ``r`` times the wheels' row
    plus the pendulum's row is free of ``u``:
    ``(r M11 + M12) x'' + (r M12 + M22) theta'' = m_p g ell theta``; with
    ``k = (r M12 + M22) / (r M11 + M12)`` it reads ``(r M11 + M12) y'' = m_p g ell theta``,
    and the wheels' row gives ``u = r (M11 x'' + M12 theta'')``. Speeding up, the robot
    leans forward first and its wheels move back (the pendulum's non-minimum phase).
    """

    lean: float  # rad per m/s^2
    offset: float  # m per rad (k)
    accel_torque: float  # N·m per m/s^2 (r M11)
    snap_torque: float  # N·m per m/s^4


def acceleration_feedforward(p: PendulumParams) -> Feedforward:
    """:class:`Feedforward` of the pendulum ``p``."""
    r, ell, m_p = p.wheel_radius, p.com_height, p.pendulum_mass
    m11 = m_p + p.wheel_mass + p.wheel_inertia / r**2
    m12 = m_p * ell
    m22 = p.pendulum_inertia + m_p * ell**2
    k = (r * m12 + m22) / (r * m11 + m12)
    lean = (r * m11 + m12) / (m_p * p.gravity * ell)
    return Feedforward(lean, k, r * m11, r * (m12 - m11 * k) * lean)


def _feedforward_row(spec: RobotSpec, length: float) -> tuple[float, float, float, float]:
    f = acceleration_feedforward(pendulum_params(spec, length))
    return f.lean, f.offset, f.accel_torque, f.snap_torque


@lru_cache(maxsize=32)
def feedforward_schedule(spec: RobotSpec, n: int = 12) -> LengthTable:
    """:func:`acceleration_feedforward`'s four numbers (lean, offset, accel_torque,
    snap_torque) over leg length."""
    return _tabulate(spec, lambda length: _feedforward_row(spec, length), n)
