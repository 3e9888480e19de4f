"""W-JBD: the wheeled-bipedal jumping model. Pure functions, no MuJoCo.

Two models of the same jump (vertical, legs under the hips, body upright):

``paper`` -- the equations of Zhuang et al. (2021), as corrected in
``shared/reference/original.md`` (M = total mass, m_b = lifted mass, l = link
length, 2 l eta = leg-length change of the flight crouch):

- lift-off is a momentum exchange, ``m_b v_b = M v_com``;
- ballistic flight, ``h_c = v_com^2 / (2 g)``;
- the flight crouch raises the wheels by ``(m_b / M) 2 l eta``;
- so ``h_w = v_com^2/(2g) + (m_b/M) 2 l eta`` and
  ``v_b = (M/m_b) sqrt(2 g (h_w - (m_b/M) 2 l eta))``;
- the virtual spring ``K_s dL^2 - 2 m_b g dL = 2 g h_w M^2/m_b - 4 g l eta M``.

``refined`` -- the same jump integrated in time, with the terms the printed
model leaves out (each found in a MuJoCo prototype to cost 12-25 % of height):

1. *Unpowered rise*: after the torque is cut the leg keeps extending while
   gravity slows the body; lift-off is not at the cut.
2. *Lift-off by dynamics*: the wheels leave when the ground force
   ``N = (m_h + m_k c') L'' + m_k c'' L'^2 + M g`` reaches zero, i.e. when the
   decelerating leg pulls the axle mass up, not at a fixed straight leg.
3. *Knee damping*: ``-b q_knee'`` per knee (2-3 N·m at 20-30 rad/s).
4. *Mass placement*: the hip mass (body, thighs) moves with the hip, the knee
   motors on the knee's arc (vertical and horizontal speed), the calves, axle
   masses and wheels stay on the ground until lift-off -- so the moving mass
   is about 5.3 kg, not m_b = 5.6 kg.
5. *Finite flight crouch*: the legs follow the controller's minimum-jerk tuck
   from the lift-off length; the clearance is the highest wheel point over the
   flight, so a short flight that cannot finish the crouch is accounted for.
6. The same torque profile object as the controller, including the predicted
   in-step cut, and the motors' torque-speed derating.
7. *A compliant floor*: with ``release_time`` the wheels leave when
   ``N <= release_time * (-N')`` (the floor lets go of a wheel whose load falls
   fast, :data:`SPRING_RELEASE_TIME`), not at N = 0: a spring push loses its tail.

Stance dynamics use the leg length ``L`` as coordinate (axle fixed); flight
uses the CoM, which is ballistic, and the commanded leg length.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from wheeljump import kinematics, leg_range
from wheeljump.errors import InputError
from wheeljump.robot import RobotSpec

if TYPE_CHECKING:
    from wheeljump.profiles import PushProfile

MODELS = ("refined", "paper")
RK4_SUBSTEPS = 2  # per control step in the refined model's push-off (4: within 0.05 %)
# s: the compliant floor lets go of a wheel whose load falls fast. With the simulation's
# floor contact (model.CONTACT_SOLREF / SOLIMP), a spring push's wheels leave the ground
# when the rigid-floor ground force N is about this time times its rate of fall, -N',
# well before N = 0 (measured: the lift-off lengths of W-JBD jumps at 0.2-0.5 m match
# for 0.022-0.025 s; 0.021 s puts their clearances within 1.2 % of the asked, against
# 5-7 % short with N = 0 once the wheels no longer strike the ground again). A torque
# step (the velocity cut) releases at once anyway; the spring solves use it.
SPRING_RELEASE_TIME = 0.021


def check_model(name: str) -> str:
    if name not in MODELS:
        raise InputError(f"unknown model {name!r}; valid models: {', '.join(MODELS)}")
    return name


# ---------------------------------------------------------------- the paper's model
def crouch_gain(spec: RobotSpec, liftoff_length: float, tuck_length: float) -> float:
    """(m_b/M) 2 l eta: wheel rise relative to the CoM from the flight crouch (m)."""
    return spec.lifted_mass / spec.total_mass * (liftoff_length - tuck_length)


def paper_takeoff_speed(
    spec: RobotSpec, clearance: float, liftoff_length: float, tuck_length: float
) -> float:
    """Body take-off speed (m/s) for wheel clearance ``clearance`` (m), paper's model."""
    rest = clearance - crouch_gain(spec, liftoff_length, tuck_length)
    if rest <= 0:
        return 0.0
    return spec.total_mass / spec.lifted_mass * math.sqrt(2 * spec.gravity * rest)


def paper_clearance(
    spec: RobotSpec, takeoff_speed: float, liftoff_length: float, tuck_length: float
) -> float:
    """Inverse of :func:`paper_takeoff_speed`: clearance (m) for a body take-off speed."""
    v_com = spec.lifted_mass / spec.total_mass * takeoff_speed
    return v_com**2 / (2 * spec.gravity) + crouch_gain(spec, liftoff_length, tuck_length)


def paper_squat_depth(
    spec: RobotSpec, clearance: float, stiffness: float, rest_length: float, tuck_length: float | None = None
) -> float:
    """Spring compression dL (m) for clearance (m): the paper's final W-JBD equation.

    ``K dL^2 - 2 m_b g dL = 2 g h M^2/m_b - 4 g l eta M`` with ``2 l eta = L_0 - L_tuck``;
    the crouch goes back to the squat (``tuck_length = L_0 - dL``) unless given.
    Solved by fixed-point iteration when the tuck is the squat itself.
    """
    m, mb, g = spec.total_mass, spec.lifted_mass, spec.gravity
    dl = 0.0
    for _ in range(100):
        tuck = rest_length - dl if tuck_length is None else tuck_length
        two_l_eta = rest_length - tuck
        c = 2 * g * clearance * m * m / mb - 2 * g * two_l_eta * m
        disc = (2 * mb * g) ** 2 + 4 * stiffness * c
        if disc < 0:
            return 0.0
        new = (2 * mb * g + math.sqrt(disc)) / (2 * stiffness)
        if abs(new - dl) < 1e-12:
            break
        dl = new
    return dl


def slip_squat_depth(spec: RobotSpec, clearance: float, stiffness: float) -> float:
    """Plain SLIP (a point mass m_b on a spring, no wheels, no crouch): compression (m).

    Energy balance ``K dL^2 / 2 = m_b g (h + dL)``.
    """
    mb, g, k = spec.lifted_mass, spec.gravity, stiffness
    return (mb * g + math.sqrt((mb * g) ** 2 + 2 * k * mb * g * clearance)) / k


# ---------------------------------------------------------------- the refined model
@dataclass(frozen=True)
class JumpPrediction:
    """What a model predicts of one push-off and flight (SI)."""

    clearance: float  # m, highest wheel bottom in flight
    takeoff_speed: float  # m/s, body vertical speed at lift-off
    liftoff_length: float  # m
    pushoff_energy: float  # J, positive work of both knees until lift-off
    push_duration: float  # s, push start to lift-off
    flight_time: float  # s
    lifted_off: bool


@dataclass(frozen=True)
class _Masses:
    hip: float  # body + thighs
    knee: float  # knee motors
    axle: float  # calves, axle masses, wheels
    total: float


def _masses(spec: RobotSpec) -> _Masses:
    lg, wh = spec.leg, spec.wheel
    hip = spec.body.mass + 2 * lg.thigh_mass
    knee = 2 * lg.knee_motor_mass
    axle = 2 * (lg.calf_mass + wh.axle_mass + wh.mass)
    return _Masses(hip, knee, axle, hip + knee + axle)


def _knee_geometry(spec: RobotSpec, length: float) -> tuple[float, float, float, float]:
    """Knee height above the axle c(L), c', c'', and the squared horizontal knee rate factor."""
    l1, l2 = spec.leg.thigh_length, spec.leg.calf_length
    c = (l2 * l2 - l1 * l1 + length * length) / (2 * length)
    dc = 0.5 - (l2 * l2 - l1 * l1) / (2 * length * length)
    ddc = (l2 * l2 - l1 * l1) / length**3
    s2 = max(l2 * l2 - c * c, 1e-12)
    ds2 = (c * dc) ** 2 / s2  # (ds/dL)^2, s = horizontal knee offset
    return c, dc, ddc, ds2


def predict(
    spec: RobotSpec,
    profile: PushProfile,
    squat_length: float,
    tuck_length: float,
    tuck_time: float,
    extension_ratio: float = 0.9,
    holding_torque: float | None = None,
    max_push_time: float = 0.6,
    brake_time: float | None = None,
    reach_ratio: float = 0.97,
    release_time: float = 0.0,
) -> JumpPrediction:
    """Integrate push-off and flight for ``profile`` (see :mod:`profiles`) from the squat.

    The flight tuck is the baselines' quintic from the lift-off length and rate, or, with
    ``brake_time`` (s), the smooth plans' :class:`kinematics.Tuck` (brake within
    ``reach_ratio`` of the leg's reach, then tuck).

    With ``release_time`` (s) > 0 the wheels leave once the ground force ``N`` is at most
    ``release_time`` times its fall over the last control step (per s).

    The profile is reset and driven exactly as the controller drives it, at the
    control period ``spec.sim.timestep``; the leg dynamics are integrated with
    RK4 in :data:`RK4_SUBSTEPS` sub-steps per control step.
    """
    ms = _masses(spec)
    g, dt = spec.gravity, spec.sim.timestep
    b = spec.actuators.knee_damping
    lim, w_max = spec.actuators.knee_torque_limit, spec.actuators.joint_speed_limit
    load = (ms.total - ms.axle) * g / 2
    q0 = kinematics.knee_angle(spec, squat_length)
    if holding_torque is None:
        holding_torque = load * -kinematics.dlength_dknee(spec, q0)
    profile.reset(holding_torque)

    def accel(length: float, rate: float, tau: float) -> tuple[float, float]:
        """(L'', ground force N) in stance for total knee torque ``tau`` (both knees, N·m)."""
        q = kinematics.knee_angle(spec, length)
        jac = -kinematics.dlength_dknee(spec, q)  # m/rad
        c, dc, ddc, ds2 = _knee_geometry(spec, length)
        m_ll = ms.hip + ms.knee * (dc * dc + ds2)
        # d(m_ll)/dL term via a one-sided difference (smooth function of L).
        eps = 1e-6
        c2, dc2, _, ds22 = _knee_geometry(spec, length + eps)
        dm = ms.knee * ((dc2 * dc2 + ds22) - (dc * dc + ds2)) / eps
        q_gen = tau / jac - 2 * b * rate / (jac * jac) - g * (ms.hip + ms.knee * dc)
        acc = (q_gen - 0.5 * dm * rate * rate) / m_ll
        ground = (ms.hip + ms.knee * dc) * acc + ms.knee * ddc * rate * rate + ms.total * g
        return acc, ground

    length, rate, t, work = squat_length, 0.0, 0.0, 0.0
    vz_prev, lifted, released = 0.0, False, False
    ground_last: float | None = None  # N, the ground force at the end of the last step
    l_max = extension_ratio * spec.max_length
    while t < max_push_time:
        q = kinematics.knee_angle(spec, length)
        jac = -kinematics.dlength_dknee(spec, q)
        vz = rate  # axle on the ground: body speed = leg extension rate
        az = (vz - vz_prev) / dt if t > 0 else 0.0
        vz_prev = vz
        tau = profile.torque(t, vz, az, length, jac, dt)
        if tau == 0.0 and t > dt:
            released = True
        if released and rate <= 0.0:
            lifted = rate > -1e-9
            break
        if math.isfinite(w_max):
            knee_speed = rate / jac
            tau = min(tau, lim * max(0.0, 1.0 - knee_speed / w_max))
        tau2 = 2 * tau
        # RK4 on (L, L'), torque held over the control step.
        h = dt / RK4_SUBSTEPS
        lifted_now = False
        for _ in range(RK4_SUBSTEPS):
            k1l, (k1v, _) = rate, accel(length, rate, tau2)
            k2l, (k2v, _) = rate + h / 2 * k1v, accel(length + h / 2 * k1l, rate + h / 2 * k1v, tau2)
            k3l, (k3v, _) = rate + h / 2 * k2v, accel(length + h / 2 * k2l, rate + h / 2 * k2v, tau2)
            k4l, (k4v, _) = rate + h * k3v, accel(length + h * k3l, rate + h * k3v, tau2)
            new_length = length + h / 6 * (k1l + 2 * k2l + 2 * k3l + k4l)
            new_rate = rate + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
            work += max(0.0, tau2 * (new_length - length) / jac)
            length, rate = min(new_length, l_max), new_rate
            t += h
            _, ground = accel(length, rate, tau2)
            if ground <= 0.0 or length >= l_max:
                lifted_now = True
                break
        if lifted_now:
            lifted = True
            break
        if (
            release_time > 0.0
            and ground_last is not None
            and ground <= release_time * (ground_last - ground) / dt
        ):
            lifted = True  # the compliant floor lets go of the wheels
            break
        ground_last = ground
        if rate < 0.0 and t > 0.05:  # the push could not lift the robot
            break
    if not lifted:
        return JumpPrediction(0.0, rate, length, work, t, 0.0, False)
    # Flight: the CoM is ballistic; the leg follows the controller's quintic tuck from
    # its length and extension rate at the tuck start (the momentum exchange with the
    # wheels happens as the tuck stops the extension). The re-extension for landing
    # starts at the apex, after the wheels' highest point, so it is not needed here.
    c, dc, _, _ = _knee_geometry(spec, length)
    v_com = (ms.hip * rate + ms.knee * dc * rate) / ms.total
    offset0 = (ms.hip * length + ms.knee * c) / ms.total  # axle below the CoM
    z_com0 = spec.wheel.radius + offset0
    best, t_f, step = 0.0, 0.0, 0.0005
    l_start = length
    tuck = (
        kinematics.Tuck(length, rate, tuck_length, tuck_time, reach_ratio * spec.max_length, brake_time)
        if brake_time is not None
        else None
    )
    t_tucked = tuck.end_time if tuck is not None else tuck_time  # s after lift-off
    cc = _knee_geometry(spec, tuck_length)[0]
    tucked_offset = (ms.hip * tuck_length + ms.knee * cc) / ms.total  # axle below the CoM
    while t_f < t_tucked or v_com - g * t_f > 0.0:  # until tucked and past the CoM apex
        t_f += step
        z_com = z_com0 + v_com * t_f - 0.5 * g * t_f * t_f
        leg = (
            tuck.at(t_f)[0]
            if tuck is not None
            else kinematics.quintic(l_start, rate, tuck_length, tuck_time, t_f)[0]
        )
        cc = _knee_geometry(spec, leg)[0]
        z_axle = z_com - (ms.hip * leg + ms.knee * cc) / ms.total
        best = max(best, z_axle - spec.wheel.radius)
        if z_axle <= spec.wheel.radius and t_f > 0.01:  # landed before the tuck ended
            return JumpPrediction(best, rate + 0.0, length, work, t, t_f, True)
    # Tucked and falling: the axle follows the CoM down to the ground (quadratic).
    drop = z_com0 - tucked_offset - spec.wheel.radius  # axle height above touchdown at t=0
    tf = (v_com + math.sqrt(max(v_com * v_com + 2 * g * drop, 0.0))) / g
    return JumpPrediction(best, rate + 0.0, length, work, t, tf, True)


def _bisect(f: Callable[[float], float], lo: float, hi: float, target: float, iters: int = 40) -> float:
    flo = f(lo)
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if (f(mid) - target) * (flo - target) > 0:
            lo, flo = mid, f(mid)
        else:
            hi = mid
    return 0.5 * (lo + hi)


def max_clearance(spec: RobotSpec, tuck_time: float = 0.08) -> float:
    """Highest wheel clearance (m) within the limits: full torque from the deepest squat
    (the stroke's shortest leg) until lift-off, tucking back to it (refined model)."""
    from wheeljump.profiles import Velocity

    deepest = leg_range.shortest_leg(spec)
    prof = Velocity(math.inf, spec.actuators.knee_torque_limit)
    return predict(spec, prof, deepest, deepest, tuck_time).clearance


_MODEL_REACH: dict[tuple[str, float], float] = {}


def model_reach_max(spec: RobotSpec, tuck_time: float = 0.08) -> float:
    """The model's reach: :func:`max_clearance` rounded down to mm (m), cached per robot.

    This is what the refined model predicts, not what the robot does: the highest push
    pitches the body and swings the wheels, which the model leaves out. The range a height
    is checked against is the simulated robot's, :func:`wheeljump.reach.reachable_max`.
    """
    key = (spec.hash(), tuck_time)
    if key not in _MODEL_REACH:
        _MODEL_REACH[key] = math.floor(max_clearance(spec, tuck_time) * 1000) / 1000
    return _MODEL_REACH[key]


def solve_spring_squat(
    spec: RobotSpec, clearance: float, stiffness: float, rest_length: float, tuck_time: float
) -> float:
    """Squat length (m) for which the spring push reaches ``clearance`` (refined model, the
    compliant floor's release); the flight crouch returns to the squat length, as the original."""
    from wheeljump.profiles import Spring

    lim = spec.actuators.knee_torque_limit

    def f(squat: float) -> float:
        prof = Spring(stiffness, rest_length, lim)
        return predict(spec, prof, squat, squat, tuck_time, release_time=SPRING_RELEASE_TIME).clearance

    lo = leg_range.shortest_leg(spec)
    hi = min(rest_length, spec.max_length) - 1e-3
    return _bisect(f, hi, lo, clearance)


def solve_spring_stiffness(
    spec: RobotSpec,
    clearance: float,
    squat_length: float,
    rest_length: float,
    tuck_time: float,
    lo: float = 100.0,
    hi: float = 20000.0,
) -> float:
    """Stiffness K_s (N/m) for which the spring push from ``squat_length`` reaches
    ``clearance`` (refined model): for heights the default spring cannot reach even from
    the deepest squat."""
    from wheeljump.profiles import Spring

    lim = spec.actuators.knee_torque_limit

    def f(k: float) -> float:
        prof = Spring(k, rest_length, lim)
        return predict(
            spec, prof, squat_length, squat_length, tuck_time, release_time=SPRING_RELEASE_TIME
        ).clearance

    return _bisect(f, lo, hi, clearance)


def solve_takeoff_speed(
    spec: RobotSpec,
    make_profile: Callable[[float], PushProfile],
    clearance: float,
    squat_length: float,
    tuck_length: float,
    tuck_time: float,
    lo: float = 0.3,
    hi: float = 8.0,
    xtol: float = 1e-4,
    brake_time: float | None = None,
    guess: float | None = None,
) -> float:
    """Speed threshold (m/s) for which the refined model's clearance is ``clearance`` (m).

    ``make_profile(threshold)`` builds the profile for a threshold; ``brake_time`` (s) is
    :func:`predict`'s (None: the baselines' quintic tuck, no brake). Brent's method to
    ``xtol`` (m/s), about 8 model runs. If no threshold in ``[lo, hi]`` reaches the
    clearance, the end of the range nearest to it. A ``guess`` (m/s) first tries the
    bracket ``[0.8, 1.25] * guess``.
    """
    from scipy.optimize import brentq

    def f(v: float) -> float:
        return (
            predict(
                spec, make_profile(v), squat_length, tuck_length, tuck_time, brake_time=brake_time
            ).clearance
            - clearance
        )

    if guess is not None and lo < 0.8 * guess and 1.25 * guess < hi:
        g_lo, g_hi = 0.8 * guess, 1.25 * guess
        if f(g_lo) < 0.0 < f(g_hi):
            return float(brentq(f, g_lo, g_hi, xtol=xtol))
    f_lo, f_hi = f(lo), f(hi)
    if f_lo >= 0.0:
        return lo
    if f_hi <= 0.0:
        return hi
    return float(brentq(f, lo, hi, xtol=xtol))
