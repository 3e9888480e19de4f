"""The jump phase machine: a state snapshot in, six joint torques out. No MuJoCo here.

Phases (:data:`wheeljump.trajectory.PHASE_NAMES`): STANCE (balance on the
wheels, leg height tracked along smooth minimum-jerk trajectories; the squat to
the take-off posture is a STANCE height change) -> PUSH (knee torque from the
plan's push profile, until the plan's flight law calls the lift-off) -> FLIGHT
(the plan's flight law: the legs tuck, then re-extend for landing) -> LANDING
(the plan's landing law: compliant legs, balance on the wheels, then back up to
the stance height). The laws live in :mod:`laws`; when to squat, push and call
the jump landed is the :mod:`sequencer`'s job.

Hips in push-off: they hold the hip->axle line vertical under the CoM (the
squat constraint, as a function of the measured knee angle), with the body
upright. This keeps the push vertical, so the 1-D W-JBD model applies and the
landing posture is repeatable, at the cost of a small hip torque (a few N·m).
In flight the legs keep the same posture relative to the body.

Sign conventions (see :mod:`kinematics`): pushing the ground away takes a
negative knee torque. Torque tuples are ordered like :data:`ACTUATORS`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from wheeljump import balance, kinematics
from wheeljump.laws import CompliantLanding, FlightLaw, LandingLaw, SmoothTuckFlight, StiffTuckFlight
from wheeljump.postures import HeightTrajectory, PostureTable, posture_table
from wheeljump.profiles import PushProfile
from wheeljump.robot import RobotSpec
from wheeljump.trajectory import FLIGHT, LANDING, PHASE_NAMES, PUSH, STANCE

# The order of the six torques of a control step: the model's actuator names
ACTUATORS = ("left_hip", "left_knee", "left_wheel", "right_hip", "right_knee", "right_wheel")

Torques = tuple[float, float, float, float, float, float]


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


@dataclass(frozen=True)
class ControllerConfig:
    """Gains and timings of the phase machine and its laws (named, documented constants)."""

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
    knee_torque_rate_limit: float | None = None  # N·m/s, knee command slew of the
    # slew-limited flight laws (smooth plans), from push start to touchdown; None: no limit
    smooth_flight_knee_kp: float = 40.0  # N·m/rad, flight knee gains of smooth plans: soft
    smooth_flight_knee_kd: float = 1.0  # N·m·s/rad  (the feed-forward does the tracking)
    brake_time: float = 0.05  # s, smooth plans: stop the leg's extension after lift-off
    reach_ratio: float = 0.97  # the braking leg stays within this fraction of its reach
    balance: balance.BalanceConfig = field(default_factory=balance.BalanceConfig)


@dataclass(frozen=True)
class JumpPlan:
    """Everything the controller needs to jump (made by :mod:`plans`).

    The profile and the laws keep the state of the jump they drive (reset when
    their phase starts): run one jump of a plan at a time.
    """

    squat_length: float  # m, take-off posture
    tuck_length: float  # m, leg length at the top of the flight
    landing_length: float  # m, leg length at touchdown
    profile: PushProfile
    flight: FlightLaw = field(default_factory=StiffTuckFlight)
    landing: LandingLaw = field(default_factory=CompliantLanding)
    tuck_time: float | None = None  # s, flight tuck duration (None: the config's)
    config: ControllerConfig = field(default_factory=ControllerConfig)  # the controller's


class WheelBalance:
    """The wheels' balance and yaw loops around a moving odometry reference."""

    def __init__(self, spec: RobotSpec, cfg: ControllerConfig) -> None:
        self.gains = balance.schedule(spec, cfg.balance)
        self.yaw_kp, self.yaw_kd = balance.yaw_gains(spec, cfg.balance)
        self.x_ref: float | None = None  # m, odometry; set at the first step
        self.speed_ref = 0.0  # m/s, forward speed command
        self.yaw_ref = 0.0  # rad
        self._radius = spec.wheel.radius  # m
        self._dt = spec.sim.timestep  # s, control period
        self._limit = spec.actuators.wheel_torque_limit  # N·m

    def axle_position(self, s: State) -> float:
        """Wheel odometry: axle x (m) from the wheels' absolute angles."""
        ang = 0.0
        for i in (0, 1):
            ang += s.pitch + s.q_hip[i] + s.q_knee[i] + s.q_wheel[i]
        return self._radius * ang / 2

    def axle_speed(self, s: State) -> float:
        """Axle forward speed (m/s) from the wheels' absolute rates."""
        rate = 0.0
        for i in (0, 1):
            rate += s.pitch_rate + s.dq_hip[i] + s.dq_knee[i] + s.dq_wheel[i]
        return self._radius * rate / 2

    def torques(self, s: State, length: float) -> tuple[float, float]:
        """(left, right) wheel torques (N·m) at leg length ``length`` (m)."""
        k = self.gains.at(length)
        if self.x_ref is None:
            self.x_ref = self.axle_position(s)
        self.x_ref += self.speed_ref * self._dt
        x = self.axle_position(s) - self.x_ref
        v = self.axle_speed(s) - self.speed_ref
        u = -(k[0] * x + k[1] * s.pitch + k[2] * v + k[3] * s.pitch_rate)
        d = -(self.yaw_kp * (s.yaw - self.yaw_ref) + self.yaw_kd * s.yaw_rate)
        lim = self._limit
        return min(max(u / 2 - d, -lim), lim), min(max(u / 2 + d, -lim), lim)


def _pack(
    limits: tuple[float, float], hips: list[float], knees: list[float], wheels: tuple[float, float]
) -> Torques:
    """Actuator-ordered torques, hips and knees clamped to their ``limits`` (N·m)."""
    hl, kl = limits
    return (
        min(max(hips[0], -hl), hl),
        min(max(knees[0], -kl), kl),
        wheels[0],
        min(max(hips[1], -hl), hl),
        min(max(knees[1], -kl), kl),
        wheels[1],
    )


def _no_landing(c: Controller, s: State) -> Torques:
    raise RuntimeError("a landing step before any push: start_push() sets the plan's landing law")


class Controller:
    """Balance, height control and the jump phase machine (the context of the laws)."""

    def __init__(self, spec: RobotSpec, cfg: ControllerConfig = ControllerConfig()) -> None:
        self.spec, self.cfg = spec, cfg
        self.postures = posture_table(spec)
        self.wheels = WheelBalance(spec, cfg)
        lg, wh = spec.leg, spec.wheel
        # Weight each leg carries above its axle (N): everything but wheel, axle mass and calf.
        self._leg_load = (spec.total_mass - 2 * (wh.mass + wh.axle_mass + lg.calf_mass)) * spec.gravity / 2
        lower = lg.calf_mass + wh.mass + wh.axle_mass  # kg below the knee, per leg
        upper = (spec.total_mass - 2 * lower) / 2  # kg above it, per leg
        self.leg_reduced_mass = upper * lower / (upper + lower)  # kg
        self.dt = spec.sim.timestep  # s, control period
        self._limits = (spec.actuators.hip_torque_limit, spec.actuators.knee_torque_limit)  # N·m
        self.reach = cfg.extension_ratio * spec.max_length  # m, push-off ends here at the latest
        self.phase = STANCE
        self.height = HeightTrajectory(cfg.stance_length, cfg.stance_length, 0.0, 1.0)
        self.plan: JumpPlan | None = None  # set at push start
        self.events: dict[str, float] = {}  # s: push_start, speed_cut, liftoff, apex, ...
        self.push_start = 0.0  # s
        self._prev_vz = 0.0  # m/s, body vertical speed of the last step
        self._prev_knee_cmd = [0.0, 0.0]  # N·m, last knee commands (the slew limit's base)
        self._released = False  # the push torque reached zero
        self._slew_step: float | None = None  # N·m per step, the plan's knee slew limit
        self._landing_step: Callable[[Controller, State], Torques] = _no_landing  # the plan's

    # ---- commands -----------------------------------------------------------
    def set_height(self, length: float, t: float, duration: float | None = None) -> None:
        """Move smoothly to leg length ``length`` (m) starting at time ``t`` (s)."""
        current, _ = self.height.at(t)
        self.height = HeightTrajectory(current, length, t, duration or self.cfg.squat_time)

    def start_push(self, plan: JumpPlan, state: State) -> None:
        """Begin the push-off of ``plan`` now (the robot should hold the squat posture)."""
        self.plan = plan
        self._landing_step = plan.landing.step
        self.phase = PUSH
        self.push_start = state.t
        self._released = False
        lim = self.cfg.knee_torque_rate_limit
        self._slew_step = lim * self.dt if lim is not None and plan.flight.slew_limited else None
        q_knee = 0.5 * (state.q_knee[0] + state.q_knee[1])
        plan.profile.reset(-self.gravity_knee_torque(q_knee))
        self.events["push_start"] = state.t

    # ---- helpers of the laws ------------------------------------------------
    @property
    def jump_plan(self) -> JumpPlan:
        """The plan of the jump under way (after :meth:`start_push`)."""
        assert self.plan is not None, "no push started"
        return self.plan

    @property
    def tuck_time(self) -> float:
        """Flight tuck duration (s): the plan's, else the config's."""
        t = self.plan.tuck_time if self.plan is not None else None
        return self.cfg.tuck_time if t is None else t

    def leg_length(self, s: State) -> float:
        """Mean leg length (m) from the measured knee angles."""
        return kinematics.leg_length(self.spec, 0.5 * (s.q_knee[0] + s.q_knee[1]))

    def gravity_knee_torque(self, q_knee: float) -> float:
        """Knee torque that carries the robot's weight statically (N·m, negative)."""
        return self._leg_load * kinematics.dlength_dknee(self.spec, q_knee)

    def joint_pd(
        self, s: State, length: float, rate: float, kp: float, kd: float
    ) -> tuple[list[float], list[float]]:
        """Hip and knee torques tracking the squat posture at ``length`` (m) moving at ``rate``
        (m/s): PD with knee gains ``kp``, ``kd`` plus the knees' gravity feed-forward."""
        qh, qk, dh, dk = self.postures.at(length)
        ff = self.gravity_knee_torque(qk)
        hip_kp, hip_kd = self.cfg.hip_kp, self.cfg.hip_kd
        hips = [
            hip_kp * (qh - s.q_hip[0]) + hip_kd * (dh * rate - s.dq_hip[0]),
            hip_kp * (qh - s.q_hip[1]) + hip_kd * (dh * rate - s.dq_hip[1]),
        ]
        knees = [
            ff + kp * (qk - s.q_knee[0]) + kd * (dk * rate - s.dq_knee[0]),
            ff + kp * (qk - s.q_knee[1]) + kd * (dk * rate - s.dq_knee[1]),
        ]
        return hips, knees

    def stance(self, s: State, length: float, rate: float, kp: float, kd: float) -> Torques:
        """Balance on the wheels with the legs on the posture at ``length`` (m)."""
        hips, knees = self.joint_pd(s, length, rate, kp, kd)
        self._prev_knee_cmd = knees
        return _pack(self._limits, hips, knees, self.wheels.torques(s, length))

    # ---- the step -----------------------------------------------------------
    def step(self, s: State) -> Torques:
        """Six torques (N·m) for this control step, ordered like :data:`ACTUATORS`."""
        az = (s.base_vz - self._prev_vz) / self.dt
        self._prev_vz = s.base_vz
        if self.phase == STANCE:
            length, rate = self.height.at(s.t)
            return self.stance(s, length, rate, self.cfg.knee_kp, self.cfg.knee_kd)
        if self.phase == PUSH:
            return self._push(s, az)
        if self.phase == FLIGHT:
            return self._flight(s)
        return self._landing_step(self, s)

    def _slew(self, knees: list[float]) -> list[float]:
        """Knee commands within the slew limit of the last ones (if the plan has one)."""
        step, prev = self._slew_step, self._prev_knee_cmd
        if step is None:
            return knees
        return [
            min(max(knees[0], prev[0] - step), prev[0] + step),
            min(max(knees[1], prev[1] - step), prev[1] + step),
        ]

    def _push(self, s: State, az: float) -> Torques:
        plan, dt = self.jump_plan, self.dt
        t = s.t - self.push_start
        length = self.leg_length(s)
        jac = -kinematics.dlength_dknee(self.spec, 0.5 * (s.q_knee[0] + s.q_knee[1]))
        push = plan.profile.torque(t, s.base_vz, az, length, jac, dt)
        if "speed_cut" not in self.events:
            t_cut = plan.profile.cut_time()
            if t_cut is not None:
                self.events["speed_cut"] = self.push_start + t_cut
        # Hips hold the hip->axle line under the CoM for the measured knee angle.
        hips = [
            self.cfg.hip_kp * (self.postures.upright_hip(qk) - s.pitch - qh) - self.cfg.hip_kd * dqh
            for qk, qh, dqh in zip(s.q_knee, s.q_hip, s.dq_hip, strict=True)
        ]
        knees = self._slew([-push, -push])
        self._prev_knee_cmd = knees
        if push == 0.0 and t > dt:
            self._released = True
        rate = 0.5 * (s.dq_knee[0] + s.dq_knee[1]) * -jac  # m/s, leg extension rate
        t0 = plan.flight.liftoff(self, s, t, length, rate, self._released)
        if t0 is not None:
            self.events["liftoff"] = t0
            self.phase = FLIGHT
            plan.flight.start(self, s, length, rate, t0)
            return self._flight(s)
        # Wheels free in push-off: balance torques here would spin the wheels against the
        # ground while the calves swing, and the friction they need lifts the wheels early.
        return _pack(self._limits, hips, knees, (0.0, 0.0))

    def _flight(self, s: State) -> Torques:
        plan, force = self.jump_plan, self.cfg.touchdown_force
        hips, knees, length = plan.flight.step(self, s)
        knees = self._slew(knees)
        self._prev_knee_cmd = knees
        if plan.flight.apex_seen and (s.wheel_force[0] > force or s.wheel_force[1] > force):
            self.events["touchdown"] = s.t
            self.phase = LANDING
            self.wheels.x_ref = self.wheels.axle_position(s)
            return plan.landing.touchdown(self, s, length)
        return _pack(self._limits, hips, knees, (0.0, 0.0))


__all__ = [
    "ACTUATORS",
    "FLIGHT",
    "LANDING",
    "PHASE_NAMES",
    "PUSH",
    "STANCE",
    "CompliantLanding",
    "Controller",
    "ControllerConfig",
    "FlightLaw",
    "HeightTrajectory",
    "JumpPlan",
    "LandingLaw",
    "PostureTable",
    "PushProfile",
    "SmoothTuckFlight",
    "State",
    "StiffTuckFlight",
    "WheelBalance",
    "posture_table",
]
