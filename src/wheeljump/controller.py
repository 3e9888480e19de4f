"""The jump phase machine: a state snapshot in, six joint torques out. No MuJoCo here.

Phases: STANCE (balance on the wheels, leg height tracked along smooth
minimum-jerk trajectories; the squat to the take-off posture is a STANCE
height change) -> PUSH (knee torque from the plan's push profile, until the
profile releases and both wheels leave the ground) -> FLIGHT (legs tuck from
the lift-off length to the tuck length, then re-extend for landing) -> LANDING
(compliant legs, balance on the wheels, then back up to the stance height).

Hips in push-off: they hold the hip->axle line vertical under the CoM (the
squat constraint, as a function of the measured knee angle), with the body
upright. The original left them passive; holding them keeps the push vertical,
so the 1-D W-JBD model applies and the landing posture is repeatable, at the
cost of a small hip torque (a few N·m). In flight the legs keep the same
posture relative to the body.

Two flight laws:
- *baseline* plans (the W-JBD spring, the velocity cut) keep the original's:
  flight starts when the leg is nearly straight (or stops extending), stiff
  knee PD on a quintic tuck from the measured extension rate (torque steps);
- *smooth* plans (BOTP): flight starts when the profile's release ramp ends
  (a time interpolated within the control step, so the jump is a continuous
  function of the plan; wheel-contact sensing proved chaotic: the wheels
  bounce on and off the ground for a few ms around lift-off). The leg then
  follows a :class:`kinematics.Tuck` (brake the extension within the reach,
  which also lifts the wheels if they are still down, then a minimum-jerk
  tuck), tracked by an inertial feed-forward (the reduced mass of the wheel,
  axle and calf against the rest, times the reference acceleration) plus a soft
  PD; every knee command is slew-limited to ``knee_torque_rate_limit``.

Sign conventions (see :mod:`kinematics`): pushing the ground away takes a
negative knee torque. Torque tuples are ordered like the actuators:
``(left hip, left knee, left wheel, right hip, right knee, right wheel)``.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Protocol

from wheeljump import balance, kinematics
from wheeljump.robot import RobotSpec

STANCE, PUSH, FLIGHT, LANDING = 0, 1, 2, 3
PHASE_NAMES = ("stance", "push", "flight", "landing")


@dataclass(slots=True)
class State:
    """What the controller sees at one control step (sensor readings, SI)."""

    t: float = 0.0  # s
    pitch: float = 0.0  # rad, positive tilts the top forward
    pitch_rate: float = 0.0  # rad/s
    yaw: float = 0.0  # rad
    yaw_rate: float = 0.0  # rad/s
    base_vz: float = 0.0  # m/s, body vertical speed (world)
    q_hip: tuple[float, float] = (0.0, 0.0)  # rad (left, right)
    dq_hip: tuple[float, float] = (0.0, 0.0)
    q_knee: tuple[float, float] = (0.0, 0.0)
    dq_knee: tuple[float, float] = (0.0, 0.0)
    q_wheel: tuple[float, float] = (0.0, 0.0)
    dq_wheel: tuple[float, float] = (0.0, 0.0)
    wheel_force: tuple[float, float] = (0.0, 0.0)  # N, normal contact force on each wheel


class PushProfile(Protocol):
    """A take-off knee torque profile (see :mod:`profiles`)."""

    def reset(self, holding_torque: float) -> None:
        """Start a push; ``holding_torque`` (N·m, >= 0) is the knee torque magnitude just before."""

    def torque(self, t: float, vz: float, az: float, length: float, jac: float,
               dt: float) -> float:
        """Knee torque magnitude (N·m, >= 0, pushing) for the step ``[t, t + dt)``.

        ``t`` is the time since push start (s), ``vz`` the body's vertical speed (m/s),
        ``az`` its last-step vertical acceleration (m/s^2, for predicting the cut),
        ``length`` the leg length (m) and ``jac`` = |dL/dq_knee| (m/rad).
        """


@dataclass(frozen=True)
class ControllerConfig:
    """Gains and timings of the phase machine (named, documented constants)."""

    hip_kp: float = 150.0  # N·m/rad
    hip_kd: float = 3.0  # N·m·s/rad
    knee_kp: float = 300.0  # N·m/rad
    knee_kd: float = 5.0  # N·m·s/rad
    landing_knee_kp: float = 60.0  # N·m/rad, compliant legs at touchdown (overdamped)
    landing_knee_kd: float = 8.0  # N·m·s/rad
    stance_length: float = 0.30  # m, leg length when standing
    squat_time: float = 0.5  # s, duration of a stance height change (minimum jerk)
    settle_time: float = 0.1  # s, balance before the squat starts
    hold_time: float = 0.1  # s, hold at the take-off posture before the push
    tuck_time: float = 0.08  # s, tuck start length -> tuck length (quintic from the
    # extension rate at the tuck start; longer tucks overshoot into the straight-leg stop)
    extension_ratio: float = 0.9  # after the push, the knees stay passive until the leg
    # reaches this fraction of its reach (or stops extending); then the tuck starts
    extend_time: float = 0.10  # s, tuck length -> landing length, started at the apex
    landing_hold_time: float = 0.4  # s, compliant hold after touchdown before rising
    liftoff_force: float = 1.0  # N, both wheels below this: airborne
    touchdown_force: float = 5.0  # N, either wheel above this after the apex: touchdown
    knee_torque_rate_limit: float | None = None  # N·m/s, knee command slew (smooth plans)
    smooth_flight_knee_kp: float = 40.0  # N·m/rad, flight knee gains of smooth plans: soft
    smooth_flight_knee_kd: float = 1.0  # N·m·s/rad  (the feed-forward does the tracking)
    brake_time: float = 0.05  # s, smooth plans: stop the leg's extension after lift-off
    reach_ratio: float = 0.97  # the braking leg stays within this fraction of its reach
    balance: balance.BalanceConfig = field(default_factory=balance.BalanceConfig)


@dataclass(frozen=True)
class JumpPlan:
    """Everything the phase machine needs to jump (made by :mod:`plans`)."""

    squat_length: float  # m, take-off posture
    tuck_length: float  # m, leg length at the top of the flight
    landing_length: float  # m, leg length at touchdown
    profile: PushProfile
    smooth: bool = False  # rate-limited push, soft flight knees: no torque steps
    tuck_time: float | None = None  # s, flight tuck duration (None: the config's)


class PostureTable:
    """Squat-constraint postures tabulated over leg length (fast interpolation)."""

    def __init__(self, spec: RobotSpec, n: int = 241) -> None:
        lo, hi = 0.98 * spec.leg.min_length, 0.999 * spec.max_length
        self.lengths = [lo + (hi - lo) * i / (n - 1) for i in range(n)]
        post = [kinematics.inverse(spec, length) for length in self.lengths]
        self.q_hip = [p.q_hip for p in post]
        self.q_knee = [p.q_knee for p in post]
        self.leg_angle = [p.leg_angle for p in post]
        # Per segment i (from lengths[i - 1] to lengths[i]; index 0 unused): its length (m)
        # and the slopes dq_hip/dL, dq_knee/dL (rad/m).
        ls = self.lengths
        self._dl = [0.0] + [ls[i] - ls[i - 1] for i in range(1, n)]
        self._dh = [0.0] + [(self.q_hip[i] - self.q_hip[i - 1]) / self._dl[i] for i in range(1, n)]
        self._dk = [0.0] + [(self.q_knee[i] - self.q_knee[i - 1]) / self._dl[i]
                            for i in range(1, n)]

    def _segment(self, length: float) -> tuple[int, float]:
        """(index i of the segment's upper end, fraction in it), clamped."""
        ls = self.lengths
        i = min(max(bisect.bisect_right(ls, length), 1), len(ls) - 1)
        return i, min(max((length - ls[i - 1]) / self._dl[i], 0.0), 1.0)

    def leg_angle_at(self, length: float) -> float:
        """Balanced leg angle (rad) at ``length`` (m)."""
        i, s = self._segment(length)
        a = self.leg_angle
        return a[i - 1] + s * (a[i] - a[i - 1])

    def at(self, length: float) -> tuple[float, float, float, float]:
        """(q_hip, q_knee, dq_hip/dL, dq_knee/dL) at ``length`` (clamped to the table)."""
        i, s = self._segment(length)
        dh, dk, dl = self._dh[i], self._dk[i], self._dl[i]
        return self.q_hip[i - 1] + s * dh * dl, self.q_knee[i - 1] + s * dk * dl, dh, dk


@lru_cache(maxsize=32)
def posture_table(spec: RobotSpec) -> PostureTable:
    """The (read-only) posture table of ``spec``, built once per spec."""
    return PostureTable(spec)


@dataclass
class HeightTrajectory:
    """Smooth leg length change from ``start`` (moving at ``start_rate``) to ``end`` at rest,
    over ``[t0, t0 + duration]``: a quintic with zero acceleration at both ends (minimum
    jerk when ``start_rate`` is 0)."""

    start: float  # m
    end: float  # m
    t0: float = 0.0  # s
    duration: float = 1.0  # s
    start_rate: float = 0.0  # m/s

    def at(self, t: float) -> tuple[float, float]:
        """(length m, rate m/s)."""
        return kinematics.quintic(self.start, self.start_rate, self.end, self.duration,
                                  t - self.t0)

    def accel(self, t: float) -> float:
        """Length acceleration (m/s^2)."""
        return kinematics.quintic_accel(self.start, self.start_rate, self.end, self.duration,
                                        t - self.t0)


class Controller:
    """Balance, height control and the jump phase machine."""

    def __init__(self, spec: RobotSpec, cfg: ControllerConfig = ControllerConfig()) -> None:
        self.spec, self.cfg = spec, cfg
        self.postures = posture_table(spec)
        self.gains = balance.schedule(spec, cfg.balance)
        self.yaw_kp, self.yaw_kd = balance.yaw_gains(spec, cfg.balance)
        lg, wh = spec.leg, spec.wheel
        # Weight each leg carries above its axle (N): everything but wheel, axle mass and calf.
        self._leg_load = (spec.total_mass - 2 * (wh.mass + wh.axle_mass + lg.calf_mass)) \
            * spec.gravity / 2
        # Per-episode constants read every step.
        self._dt = spec.sim.timestep  # s, control period
        a = spec.actuators
        self._hip_limit, self._knee_limit = a.hip_torque_limit, a.knee_torque_limit  # N·m
        self._wheel_limit = a.wheel_torque_limit  # N·m
        self._reach = cfg.extension_ratio * spec.max_length  # m, push-off ends here
        self.phase = STANCE
        self.height = HeightTrajectory(cfg.stance_length, cfg.stance_length, 0.0, 1.0)
        self.x_ref: float | None = None  # m, odometry; set at the first step
        self.speed_ref = 0.0  # m/s, forward speed command
        self.yaw_ref = 0.0
        self.plan: JumpPlan | None = None
        self.events: dict[str, float] = {}
        self._prev_vz = 0.0
        self._prev_knee_cmd = [0.0, 0.0]
        self._push_t0 = 0.0
        self._released = False
        self._tuck: HeightTrajectory | None = None
        self._smooth_tuck: kinematics.Tuck | None = None
        self._extend: HeightTrajectory | None = None  # smooth plans, after the apex
        lower = lg.calf_mass + wh.mass + wh.axle_mass  # kg below the knee, per leg
        upper = (spec.total_mass - 2 * lower) / 2  # kg above it, per leg
        self._leg_reduced_mass = upper * lower / (upper + lower)  # kg

    # ---- commands -----------------------------------------------------------
    def set_height(self, length: float, t: float, duration: float | None = None) -> None:
        """Move smoothly to leg length ``length`` (m) starting at time ``t`` (s)."""
        current, _ = self.height.at(t)
        self.height = HeightTrajectory(current, length, t, duration or self.cfg.squat_time)

    def start_push(self, plan: JumpPlan, state: State) -> None:
        """Begin the push-off of ``plan`` now (the robot should hold the squat posture)."""
        self.plan = plan
        self.phase = PUSH
        self._push_t0 = state.t
        self._released = False
        q_knee = 0.5 * (state.q_knee[0] + state.q_knee[1])
        holding = -self._gravity_knee_torque(q_knee)
        plan.profile.reset(holding)
        self.events["push_start"] = state.t

    # ---- estimation ---------------------------------------------------------
    def axle_position(self, s: State) -> float:
        """Wheel odometry: axle x (m) from the wheels' absolute angles."""
        r = self.spec.wheel.radius
        ang = 0.0
        for i in (0, 1):
            ang += s.pitch + s.q_hip[i] + s.q_knee[i] + s.q_wheel[i]
        return r * ang / 2

    def axle_speed(self, s: State) -> float:
        r = self.spec.wheel.radius
        rate = 0.0
        for i in (0, 1):
            rate += s.pitch_rate + s.dq_hip[i] + s.dq_knee[i] + s.dq_wheel[i]
        return r * rate / 2

    def leg_length(self, s: State) -> float:
        q = 0.5 * (s.q_knee[0] + s.q_knee[1])
        return kinematics.leg_length(self.spec, q)

    def _gravity_knee_torque(self, q_knee: float) -> float:
        """Knee torque that carries the robot's weight statically (N·m, negative)."""
        return self._leg_load * kinematics.dlength_dknee(self.spec, q_knee)

    # ---- the step -----------------------------------------------------------
    def step(self, s: State) -> tuple[float, float, float, float, float, float]:
        """Six torques (N·m) for this control step."""
        cfg = self.cfg
        dt = self._dt
        az = (s.base_vz - self._prev_vz) / dt
        self._prev_vz = s.base_vz
        if self.phase == STANCE:
            length, rate = self.height.at(s.t)
            return self._stance(s, length, rate, cfg.knee_kp, cfg.knee_kd)
        if self.phase == PUSH:
            return self._push(s, az, dt)
        if self.phase == FLIGHT:
            return self._flight(s)
        length, rate = self.height.at(s.t)
        if s.t < self.events["touchdown"] + cfg.landing_hold_time:
            return self._stance(s, length, rate, cfg.landing_knee_kp, cfg.landing_knee_kd)
        return self._stance(s, length, rate, cfg.knee_kp, cfg.knee_kd)

    def _wheel_torques(self, s: State, length: float) -> tuple[float, float]:
        k = self.gains.at(length)
        if self.x_ref is None:
            self.x_ref = self.axle_position(s)
        self.x_ref += self.speed_ref * self._dt
        x = self.axle_position(s) - self.x_ref
        v = self.axle_speed(s) - self.speed_ref
        u = -(k[0] * x + k[1] * s.pitch + k[2] * v + k[3] * s.pitch_rate)
        d = -(self.yaw_kp * (s.yaw - self.yaw_ref) + self.yaw_kd * s.yaw_rate)
        lim = self._wheel_limit
        left = min(max(u / 2 - d, -lim), lim)
        right = min(max(u / 2 + d, -lim), lim)
        return left, right

    def _joint_pd(self, s: State, length: float, rate: float, kp: float, kd: float,
                  hip_kp: float, hip_kd: float) -> tuple[list[float], list[float]]:
        qh, qk, dh, dk = self.postures.at(length)
        ff = self._gravity_knee_torque(qk)
        hips = [hip_kp * (qh - s.q_hip[0]) + hip_kd * (dh * rate - s.dq_hip[0]),
                hip_kp * (qh - s.q_hip[1]) + hip_kd * (dh * rate - s.dq_hip[1])]
        knees = [ff + kp * (qk - s.q_knee[0]) + kd * (dk * rate - s.dq_knee[0]),
                 ff + kp * (qk - s.q_knee[1]) + kd * (dk * rate - s.dq_knee[1])]
        return hips, knees

    def _pack(self, hips, knees, wheels):
        """Actuator-ordered torques, hips and knees clamped to their limits."""
        hl, kl = self._hip_limit, self._knee_limit
        return (min(max(hips[0], -hl), hl), min(max(knees[0], -kl), kl), wheels[0],
                min(max(hips[1], -hl), hl), min(max(knees[1], -kl), kl), wheels[1])

    def _stance(self, s, length, rate, kp, kd):
        hips, knees = self._joint_pd(s, length, rate, kp, kd, self.cfg.hip_kp, self.cfg.hip_kd)
        self._prev_knee_cmd = knees
        return self._pack(hips, knees, self._wheel_torques(s, length))

    def _rate_limited(self, knees: list[float]) -> list[float]:
        lim = self.cfg.knee_torque_rate_limit
        if lim is None or self.plan is None or not self.plan.smooth:
            return knees
        step = lim * self._dt
        out = []
        for i in (0, 1):
            prev = self._prev_knee_cmd[i]
            out.append(min(max(knees[i], prev - step), prev + step))
        return out

    def _tuck_time(self) -> float:
        t = self.plan.tuck_time if self.plan is not None else None
        return self.cfg.tuck_time if t is None else t

    def _push(self, s: State, az: float, dt: float):
        plan = self.plan
        assert plan is not None
        t = s.t - self._push_t0
        length = self.leg_length(s)
        q_mean = 0.5 * (s.q_knee[0] + s.q_knee[1])
        jac = -kinematics.dlength_dknee(self.spec, q_mean)
        push = plan.profile.torque(t, s.base_vz, az, length, jac, dt)
        # Hips hold the hip->axle line under the CoM for the measured knee angle.
        hips = []
        for i in (0, 1):
            qk = s.q_knee[i]
            leg_i = kinematics.leg_length(self.spec, qk)
            target = kinematics.hip_angle_for_leg_angle(
                self.spec, qk, self.postures.leg_angle_at(leg_i), 0.0) - s.pitch
            hips.append(self.cfg.hip_kp * (target - s.q_hip[i]) - self.cfg.hip_kd * s.dq_hip[i])
        knees = self._rate_limited([-push, -push])
        self._prev_knee_cmd = knees
        if push == 0.0 and t > dt:
            self._released = True
        rate = 0.5 * (s.dq_knee[0] + s.dq_knee[1]) * -jac  # m/s, leg extension rate
        if plan.smooth:
            end = plan.profile.release_end()
            if end is not None and t + dt >= end:
                return self._start_smooth_flight(s, length, rate, self._push_t0 + end)
            if length >= self._reach:  # pushed to the reach before the release ended
                return self._start_smooth_flight(s, length, rate, s.t)
        if length >= self._reach or (self._released and rate <= 0.0):
            self.events["liftoff"] = s.t
            self.phase = FLIGHT
            self._tuck = HeightTrajectory(length, plan.tuck_length, s.t, self._tuck_time(),
                                          max(rate, 0.0))
            self._apex_seen = False
            return self._flight(s)
        # Wheels free in push-off: balance torques here would spin the wheels against the
        # ground while the calves swing, and the friction they need lifts the wheels early.
        return self._pack(hips, knees, (0.0, 0.0))

    def _start_smooth_flight(self, s: State, length: float, rate: float, t0: float):
        """Flight from the release end ``t0`` (s, within this step): the reference starts
        from the measured length and rate, extrapolated back to ``t0``."""
        cfg = self.cfg
        self.events["liftoff"] = t0
        self.phase = FLIGHT
        self._apex_seen = False
        self._extend = None
        start = length - max(rate, 0.0) * (s.t - t0)
        self._smooth_tuck = kinematics.Tuck(start, rate, self.plan.tuck_length, self._tuck_time(),
                                            cfg.reach_ratio * self.spec.max_length,
                                            cfg.brake_time, t0)
        return self._flight(s)

    def _smooth_flight(self, s: State):
        plan, cfg, tuck = self.plan, self.cfg, self._smooth_tuck
        if not self._apex_seen and s.base_vz <= 0.0 and s.t >= tuck.end_time:
            self._apex_seen = True
            self.events["apex"] = s.t
            self._extend = HeightTrajectory(plan.tuck_length, plan.landing_length, s.t,
                                            cfg.extend_time)
        if self._extend is None:
            length, rate, acc = tuck.at(s.t)
        else:
            length, rate = self._extend.at(s.t)
            acc = self._extend.accel(s.t)
        hips, knees = self._joint_pd(s, length, rate, cfg.smooth_flight_knee_kp,
                                     cfg.smooth_flight_knee_kd, cfg.hip_kp, cfg.hip_kd)
        qk = self.postures.at(length)[1]
        # No weight on the legs in flight (drop the gravity feed-forward); the inertial one
        # makes the leg follow the reference without stiff gains.
        ff = (self._leg_reduced_mass * acc * kinematics.dlength_dknee(self.spec, qk)
              - self._gravity_knee_torque(qk))
        knees = self._rate_limited([knees[0] + ff, knees[1] + ff])
        self._prev_knee_cmd = knees
        if self._apex_seen and (s.wheel_force[0] > cfg.touchdown_force
                                or s.wheel_force[1] > cfg.touchdown_force):
            return self._touchdown(s, length)
        return self._pack(hips, knees, (0.0, 0.0))

    def _touchdown(self, s: State, length: float):
        cfg = self.cfg
        self.events["touchdown"] = s.t
        self.phase = LANDING
        self.x_ref = self.axle_position(s)
        self.height = HeightTrajectory(length, length, s.t, 1.0)
        self.set_height(cfg.stance_length, s.t + cfg.landing_hold_time)
        return self._stance(s, length, 0.0, cfg.landing_knee_kp, cfg.landing_knee_kd)

    def _flight(self, s: State):
        plan, cfg = self.plan, self.cfg
        if plan.smooth:
            return self._smooth_flight(s)
        assert plan is not None and self._tuck is not None
        in_flight = s.t - self.events["liftoff"]
        if not self._apex_seen and s.base_vz <= 0.0 and in_flight >= self._tuck_time():
            self._apex_seen = True
            self.events["apex"] = s.t
            tuck_now, _ = self._tuck.at(s.t)
            self._tuck = HeightTrajectory(tuck_now, plan.landing_length, s.t, cfg.extend_time)
        length, rate = self._tuck.at(s.t)
        kp, kd = ((cfg.smooth_flight_knee_kp, cfg.smooth_flight_knee_kd) if plan.smooth
                  else (cfg.knee_kp, cfg.knee_kd))
        hips, knees = self._joint_pd(s, length, rate, kp, kd, cfg.hip_kp, cfg.hip_kd)
        # No weight on the legs in flight: drop the gravity feed-forward.
        qk = self.postures.at(length)[1]
        ff = self._gravity_knee_torque(qk)
        knees = self._rate_limited([k - ff for k in knees])
        self._prev_knee_cmd = knees
        if self._apex_seen and (s.wheel_force[0] > cfg.touchdown_force
                                or s.wheel_force[1] > cfg.touchdown_force):
            return self._touchdown(s, length)
        return self._pack(hips, knees, (0.0, 0.0))
