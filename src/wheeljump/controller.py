"""The jump phase machine: a state snapshot in, six drive commands out. No MuJoCo here.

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

Commands: each step gives one :class:`~wheeljump.drive.DriveCommand` per joint
(ordered like :data:`ACTUATORS`): position, velocity, feed-forward torque, kp
and kd for the hips and knees (the joint drives run the PD loop on the joint's
current state, :mod:`drive`), a pure torque for the wheels. The knee commands
of push-off and flight carry the plan's slew limit, which the drives apply.

Known drive delay (the spec's ``motor_delay`` and ``torque_time_constant``): a
command sent at ``t`` acts from ``t + command_delay``. Every phase is designed
for it: the leg references (squat, tuck, landing) are sent ``command_delay``
ahead; the balance is the delay-aware LQR of :mod:`balance` on the pending
wheel commands; the take-off cut reads the body speed predicted ``cut_lead``
ahead from the measured acceleration. Without delay and lag every one of these
is exactly the controller of a direct-torque robot.

Model error: the take-off cut of a plan that knows its nominal robot's momentum
per unit of body speed (``JumpPlan.cut_share``) scales the body speed by this
robot's over the nominal one's (the ground's impulse over the weight measured
standing, :mod:`estimation`), so heavier legs or a lighter body push on to the
nominal robot's momentum; the flight trims its tuck to the plan's nominal apex;
the soft landing's stop carries the weight measured standing.

Sign conventions (see :mod:`kinematics`): pushing the ground away takes a
negative knee torque.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field, replace

from wheeljump import balance, kinematics
from wheeljump.drive import DriveCommand, lag_factor, new_command, torque_command
from wheeljump.estimation import ApexEstimate, CommandTiming, LegLoad, PushMomentum, WeightEstimate
from wheeljump.laws import (
    CompliantLanding,
    FlightLaw,
    LandingLaw,
    SmoothTuckFlight,
    StiffTuckFlight,
    airborne,
)
from wheeljump.motion import SpeedTrajectory
from wheeljump.postures import HeightTrajectory, PostureTable, posture_table
from wheeljump.profiles import PushProfile, cut_threshold, release_duration
from wheeljump.robot import DEFAULT_ROBOT, RobotSpec
from wheeljump.trajectory import FLIGHT, LANDING, PHASE_NAMES, PUSH, STANCE

CUT_SHARE_SPEED = 0.5  # of the cut's body speed: where the push's momentum share is measured

# The order of the six torques of a control step: the model's actuator names
ACTUATORS = ("left_hip", "left_knee", "left_wheel", "right_hip", "right_knee", "right_wheel")

# A control step's commands, ordered like ACTUATORS
Commands = tuple[DriveCommand, DriveCommand, DriveCommand, DriveCommand, DriveCommand, DriveCommand]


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
    flight_spin_time: float = 0.05  # s, time constant of the wheels' spin hold in a rolling flight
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
    flight_apex: float | None = None  # m, the wheels' apex this plan reaches on the nominal robot
    # (predicted as in flight, laws.SmoothTuckFlight); the tuck is trimmed by a robot's
    # difference from it. None: the plan's tuck, untrimmed.
    descent_delay: float = 0.0  # s the legs hold the tuck after the apex before the landing's
    # descent (a rolling jump over an obstacle: until the wheels are past it; moving.Crossing)
    apex_drift: tuple[tuple[float, float], ...] | None = None  # (s after lift-off, m): the
    # nominal robot's predicted apex less ``flight_apex`` at its re-trims (Controller.apex_track);
    # a robot's flight re-trims to them. None: one trim, at the brake's end.
    cut_share: float | None = None  # the nominal robot's momentum per unit of body speed in the
    # push (Controller.cut_share): a robot that carries another share pushes on to a body speed
    # scaled by the ratio (the cut on the momentum). None: the cut on the body's speed alone.
    push_rate_ratio: float | None = None  # the nominal robot's body speed per unit of the leg's
    # extension rate in the push (estimation.ApexEstimate.push_ratio): a robot with another one
    # has other links, and its flight's apex predictions scale the leg's motion by the ratio.
    # None: the spec's links.
    tracking_carry: float = 0.0  # the share of the leg's tracking error (measured less the
    # tuck's reference) the flight's trims expect still there at the apex (laws.SmoothTuckFlight):
    # 1 for an error that stays (a joint's friction), 0 for one the drive's PD takes out in time


_FREE_WHEELS = (0.0, 0.0)


class WheelBalance:
    """The wheels' balance and yaw loops around a moving odometry reference.

    With a drive delay or lag in the spec the balance is the discrete LQR on the
    delay-augmented model (:func:`balance.delay_gains`): its state holds the estimated
    lagged torque and the summed wheel commands still in the drives' queue, which
    :meth:`sent` records every control step (the controller calls it with what it sent).
    """

    def __init__(self, spec: RobotSpec, cfg: ControllerConfig) -> None:
        self.gains = balance.schedule(spec, cfg.balance)
        self.delay_steps = spec.delay_steps
        self._alpha = lag_factor(spec.sim.timestep, spec.actuators.torque_time_constant)
        method = cfg.balance.delay_compensation
        if method not in ("augmented", "predictor", "none"):
            raise ValueError(f"delay_compensation must be augmented, predictor or none, got {method!r}")
        self.delay_aware = (self.delay_steps > 0 or self._alpha != 1.0) and method != "none"
        self.delay_gains = (
            balance.delay_schedule(spec, self.delay_steps, self._alpha, cfg.balance)
            if self.delay_aware and method == "augmented"
            else None
        )
        self.model = balance.model_schedule(spec) if self.delay_aware and method == "predictor" else None
        self.pending: deque[float] = deque([0.0] * self.delay_steps)  # N·m, u_{k-d} .. u_{k-1}
        self.torque_estimate = 0.0  # N·m, the drives' summed wheel torque of the last step
        self.yaw_kp, self.yaw_kd = balance.yaw_gains(spec, cfg.balance)
        self.speed = SpeedTrajectory()  # m/s, the forward speed reference over time
        self._x0: float | None = None  # m, odometry at the speed reference's zero distance
        self.feedforward = balance.feedforward_schedule(spec)  # balance.Feedforward's numbers
        self.yaw_ref = 0.0  # rad
        self._radius = spec.wheel.radius  # m
        self._limit = spec.actuators.wheel_torque_limit  # N·m
        self._spin_gain = balance.wheel_spin_inertia(spec) / cfg.flight_spin_time  # N·m per rad/s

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

    def anchor(self, s: State) -> None:
        """Put the position reference at the axle now (at the start and at touchdown)."""
        self._x0 = self.axle_position(s) - self.speed.distance(s.t)

    def set_speed(self, trajectory: SpeedTrajectory) -> None:
        """Follow ``trajectory`` from now on (its start speed should be today's reference),
        the position reference continuous."""
        if self._x0 is not None:
            t = trajectory.t0
            self._x0 += self.speed.distance(t) - trajectory.distance(t)
        self.speed = trajectory

    def torques(self, s: State, length: float) -> tuple[float, float]:
        """(left, right) wheel torques (N·m) at leg length ``length`` (m): the LQR about the
        speed reference's motion (:class:`balance.Feedforward`: the lean, the wheels' path
        and the torque that follow it exactly on the linear model)."""
        if self._x0 is None:
            self.anchor(s)
        assert self._x0 is not None
        v_ref, a_ref, jerk, snap = self.speed.at(s.t)
        x_ref = self._x0 + self.speed.distance(s.t)
        lean = lean_rate = u_ff = 0.0
        if a_ref != 0.0 or jerk != 0.0 or snap != 0.0:  # the flat output's reference (balance)
            ff = self.feedforward.at(length)
            lean, lean_rate = ff[0] * a_ref, ff[0] * jerk
            x_ref -= ff[1] * lean
            v_ref -= ff[1] * lean_rate
            u_ff = ff[2] * a_ref + ff[3] * snap
        x = self.axle_position(s) - x_ref
        v = self.axle_speed(s) - v_ref
        pitch, pitch_rate = s.pitch - lean, s.pitch_rate - lean_rate
        if self.model is not None:  # the state when this command acts, from the linear model
            z = balance.predict(
                self.model.at(length),
                [x, pitch, v, pitch_rate],
                self.torque_estimate - u_ff,
                [c - u_ff for c in self.pending],
                self._alpha,
            )
            k = self.gains.at(length)
            u = u_ff - (k[0] * z[0] + k[1] * z[1] + k[2] * z[2] + k[3] * z[3])
        elif self.delay_gains is None:
            k = self.gains.at(length)
            u = u_ff - (k[0] * x + k[1] * pitch + k[2] * v + k[3] * pitch_rate)
        else:
            kz = self.delay_gains.at(length)
            u = u_ff - (kz[0] * x + kz[1] * pitch + kz[2] * v + kz[3] * pitch_rate)
            extra = [self.torque_estimate] if self._alpha != 1.0 else []
            for kj, zj in zip(kz[4:], extra + list(self.pending), strict=True):
                u -= kj * (zj - u_ff)
        d = -(self.yaw_kp * (s.yaw - self.yaw_ref) + self.yaw_kd * s.yaw_rate)
        lim = self._limit
        return min(max(u / 2 - d, -lim), lim), min(max(u / 2 + d, -lim), lim)

    def spin(self, s: State) -> tuple[float, float]:
        """(left, right) wheel torques (N·m) in flight: each wheel's rim speed held at the
        speed reference, so that it meets the ground at the ground's speed; free wheels
        (no torque) when the reference is standing still."""
        v_ref = self.speed.at(s.t)[0]
        if v_ref == 0.0:
            return _FREE_WHEELS
        target = v_ref / self._radius  # rad/s, absolute wheel rate
        lim = self._limit
        out = []
        for i in (0, 1):
            rate = s.pitch_rate + s.dq_hip[i] + s.dq_knee[i] + s.dq_wheel[i]
            out.append(min(max(-self._spin_gain * (rate - target), -lim), lim))
        return out[0], out[1]

    def sent(self, total: float) -> None:
        """Record the summed wheel torque command (N·m) sent this step (delay-aware mode)."""
        pending = self.pending
        if pending:
            executed = pending.popleft()
            pending.append(total)
        else:
            executed = total
        self.torque_estimate += self._alpha * (executed - self.torque_estimate)


def _pack(hips: list[DriveCommand], knees: list[DriveCommand], wheels: tuple[float, float]) -> Commands:
    """Actuator-ordered commands; the wheels get pure torques (N·m)."""
    left = new_command((0.0, 0.0, wheels[0], 0.0, 0.0, math.inf, 0.0))  # torque_command, inlined
    right = new_command((0.0, 0.0, wheels[1], 0.0, 0.0, math.inf, 0.0))
    return (hips[0], knees[0], left, hips[1], knees[1], right)


def _slew(knees: list[DriveCommand], rate: float) -> list[DriveCommand]:
    """Knee commands carrying the plan's slew limit ``rate`` (N·m/s; push and flight: the
    drives apply it)."""
    if rate == math.inf:
        return knees
    return [k._replace(torque_rate_limit=rate) for k in knees]


def _no_landing(c: Controller, s: State) -> Commands:
    raise RuntimeError("a landing step before any push: start_push() sets the plan's landing law")


JOINT_GAINS = (  # the joint PD gains of ControllerConfig: (stiffnesses, dampings)
    ("hip_kp", "knee_kp", "landing_knee_kp", "smooth_flight_knee_kp"),
    ("hip_kd", "knee_kd", "landing_knee_kd", "smooth_flight_knee_kd"),
)


def similar_gains(spec: RobotSpec, cfg: ControllerConfig) -> ControllerConfig:
    """``cfg`` with its joint PD gains, tuned on the default robot, scaled down to a smaller
    ``spec`` by dynamic similarity (as the balance's weights, ``balance.lqr_weights``): with
    the robot's mass ``M`` and leg reach ``L`` against the default robot's ``M0``, ``L0``, a
    torque scales by ``M L``, a time by ``sqrt(L)``; so a stiffness (N·m/rad) by
    ``M L / (M0 L0)`` and a damping (N·m·s/rad) by that times ``sqrt(L / L0)``, each at most 1.
    The default robot's gains are unchanged, and so are a larger robot's.

    With the default robot's gains on Upkie (5.3 kg, 0.34 m) the drives' PD, run at the
    physics rate, was within a factor 1.3 of its knee damping from going unstable: robots
    15-20 % lighter than its spec chattered between the torque limits and fell in the
    stance (its knee damping 5 N·m·s/rad; scaled 2.4). Scaled up, TITA's (27.7 kg, 3.1-3.2x)
    landed stiffer than its motors (60 N·m, not the 113 similarity would give it) could
    hold: no feasible landing in the first 20 trials at 0.35 m, where the default robot's
    gains land every height of its library."""
    mass = spec.total_mass / DEFAULT_ROBOT.total_mass
    length = spec.max_length / DEFAULT_ROBOT.max_length
    stiffness, damping = min(1.0, mass * length), min(1.0, mass * length**1.5)
    if stiffness == 1.0 and damping == 1.0:
        return cfg
    kps, kds = JOINT_GAINS
    scaled = {k: stiffness * getattr(cfg, k) for k in kps} | {k: damping * getattr(cfg, k) for k in kds}
    return replace(cfg, **scaled)


class Controller:
    """Balance, height control and the jump phase machine (the context of the laws)."""

    def __init__(self, spec: RobotSpec, cfg: ControllerConfig = ControllerConfig()) -> None:
        cfg = similar_gains(spec, cfg)
        self.spec, self.cfg = spec, cfg
        self.postures = posture_table(spec)
        self.wheels = WheelBalance(spec, cfg)
        self.load = LegLoad(spec)
        self.leg_reduced_mass = self.load.reduced_mass  # kg
        self.gravity_knee_torque = self.load.gravity_knee_torque  # knee angle -> N·m
        self.weight = WeightEstimate(spec)  # measured standing, before the push
        self.dt = spec.sim.timestep  # s, control period
        self.timing = CommandTiming(spec)
        self.command_delay, self.cut_lead = self.timing.command_delay, self.timing.cut_lead  # s
        self.reference = self.timing.reference  # send time -> reference time (s)
        self.reach = cfg.extension_ratio * spec.max_length  # m, push-off ends here at the latest
        self.phase = STANCE
        self.height = HeightTrajectory(cfg.stance_length, cfg.stance_length, 0.0, 1.0)
        self.plan: JumpPlan | None = None  # set at push start
        self.events: dict[str, float] = {}  # s: push_start, speed_cut, liftoff, apex, ...
        self.push_start = 0.0  # s
        self._released = False  # the push torque reached zero
        self._both_down = False  # both wheels on the ground since the touchdown (a bounce after)
        self._knee_rate = math.inf  # N·m/s, the knee slew limit of push and flight commands
        self._landing_step: Callable[[Controller, State], Commands] = _no_landing  # the plan's
        self.apex_estimate = ApexEstimate(spec)  # the CoM's flight, measured from push start on
        self.predicted_apex: float | None = None  # m, the wheels' apex the flight law predicted
        self.apex_track: list[tuple[float, float]] = []  # (s after lift-off, m): later predictions
        self.momentum = PushMomentum(self.weight.measured(), spec.gravity)  # reset at push start
        # The push's momentum per unit of body speed: the CoM's speed (estimation.PushMomentum)
        # plus what the release would add, over the body's speed, measured once when the body
        # reaches CUT_SHARE_SPEED of the cut's speed (the legs' masses moving, the cut ahead)
        self.cut_share: float | None = None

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
        self._both_down = False
        self.apex_estimate = ApexEstimate(self.spec)
        self.apex_estimate.nominal_ratio = plan.push_rate_ratio
        self.predicted_apex = None
        self.apex_track = []
        self.momentum = PushMomentum(self.weight.measured(), self.spec.gravity)
        self.cut_share = None
        lim = self.cfg.knee_torque_rate_limit
        self._knee_rate = lim if lim is not None and plan.flight.slew_limited else math.inf
        q_knee = 0.5 * (state.q_knee[0] + state.q_knee[1])
        plan.profile.reset(-self.gravity_knee_torque(q_knee))
        self.timing.start_push(-self.gravity_knee_torque(q_knee))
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

    def leg_rate(self, s: State) -> float:
        """Mean leg extension rate (m/s) from the measured knee angles and speeds."""
        q_knee = 0.5 * (s.q_knee[0] + s.q_knee[1])
        return 0.5 * (s.dq_knee[0] + s.dq_knee[1]) * kinematics.dlength_dknee(self.spec, q_knee)

    def joint_commands(
        self, length: float, rate: float, kp: float, kd: float, knee_offset: float = 0.0
    ) -> tuple[list[DriveCommand], list[DriveCommand]]:
        """Hip and knee drive commands tracking the squat posture at ``length`` (m) moving at
        ``rate`` (m/s): knee gains ``kp``, ``kd``, the config's hip gains, the knees' gravity
        feed-forward, and ``knee_offset`` (N·m) added to it (the drive's ``torque_offset``)."""
        qh, qk, dh, dk = self.postures.at(length)
        ff = self.gravity_knee_torque(qk)
        hip = new_command((qh, dh * rate, 0.0, self.cfg.hip_kp, self.cfg.hip_kd, math.inf, 0.0))
        knee = new_command((qk, dk * rate, ff, kp, kd, math.inf, knee_offset))
        return [hip, hip], [knee, knee]

    def stance(
        self,
        s: State,
        length: float,
        rate: float,
        kp: float,
        kd: float,
        knee_offset: float = 0.0,
        knee_rate: float = math.inf,
        measured_posture: bool = False,
    ) -> Commands:
        """Balance on the wheels with the legs on the posture at ``length`` (m); the knees'
        ``knee_offset`` (N·m) on top of the gravity feed-forward, slewed at ``knee_rate``
        (N·m/s) in the drives. With ``measured_posture``, the hips and the balance take the
        posture of the leg as it is (its measured length and rate), the knees still track
        ``length``: for soft knees that may lag their reference."""
        hips, knees = self.joint_commands(length, rate, kp, kd, knee_offset)
        if measured_posture:
            length, rate = self.leg_length(s), self.leg_rate(s)
            hips, _ = self.joint_commands(length, rate, kp, kd)
        return _pack(hips, _slew(knees, knee_rate), self.wheels.torques(s, length))

    # ---- the step -----------------------------------------------------------
    def step(self, s: State) -> Commands:
        """Six drive commands for this control step, ordered like :data:`ACTUATORS`."""
        cmds = self._step(s)
        if self.wheels.delay_aware:
            self.wheels.sent(cmds[2].torque + cmds[5].torque)
        return cmds

    def _step(self, s: State) -> Commands:
        az = self.timing.vertical_acceleration(s)
        if self.phase == STANCE:
            if self.plan is None:
                self.weight.add(s, self.dt)
            length, rate = self.height.at(self.reference(s.t))
            return self.stance(s, length, rate, self.cfg.knee_kp, self.cfg.knee_kd)
        if self.phase in (PUSH, FLIGHT):
            self._track_apex(s)
        if self.phase == PUSH:
            return self._push(s, az)
        if self.phase == FLIGHT:
            return self._flight(s)
        cmds = self._landing_step(self, s)
        force = self.cfg.touchdown_force
        if not self._both_down:  # the touchdown's first contacts, one wheel or both
            self._both_down = s.wheel_force[0] > force and s.wheel_force[1] > force
        elif airborne(self, s):  # a bounce: both wheels off the ground again after both were on it
            # Balance torques in the air only spin the wheels, and their reaction pitches
            # the body over; the wheels keep the ground's speed instead, as in flight.
            left, right = self.wheels.spin(s)
            cmds = _pack([cmds[0], cmds[3]], [cmds[1], cmds[4]], (left, right))
        return cmds

    def _track_apex(self, s: State) -> None:
        on_ground = not airborne(self, s)
        self.apex_estimate.add(s, self.leg_length(s), self.leg_rate(s), on_ground)

    def _push(self, s: State, az: float) -> Commands:
        plan, dt = self.jump_plan, self.dt
        t = s.t - self.push_start
        # The push acts cut_lead s late: the profile and the lift-off read the state then.
        q_knee, vz = self.timing.push_state(s, az)
        # The CoM's speed (the ground's impulse), predicted alike, with what the release
        # would still add if cut now (a minimum-jerk ramp's mean is half its height)
        last = abs(self.timing.push_sent[-1]) if self.timing.push_sent else 0.0  # N·m
        com_speed = self.momentum.step(s, dt, self.cut_lead)
        com_speed += 0.5 * release_duration(plan.profile, last) * self.momentum.acceleration
        threshold = cut_threshold(plan.profile)  # m/s (None: no cut)
        if self.cut_share is None and threshold is not None and vz >= CUT_SHARE_SPEED * threshold > 0.0:
            self.cut_share = com_speed / vz  # measured once, on the way to the cut
        if plan.cut_share is not None and self.cut_share is not None:
            # The cut on the momentum: a robot that carries less of it per unit of body speed
            # than the nominal one (its legs heavier, its body lighter) pushes on to a higher
            # body speed. On the nominal robot the factor is exactly 1.
            gain = self.cut_share / plan.cut_share
            vz, az = vz * gain, az * gain
        length = kinematics.leg_length(self.spec, q_knee)
        jac = -kinematics.dlength_dknee(self.spec, q_knee)
        push = plan.profile.torque(t, vz, az, length, jac, dt)
        if "speed_cut" not in self.events:
            t_cut = plan.profile.cut_time()
            if t_cut is not None:
                self.events["speed_cut"] = self.push_start + t_cut
        # Hips hold the hip->axle line under the CoM for the measured knee angle (predicted
        # to when the command acts).
        hip_kp, hip_kd = self.cfg.hip_kp, self.cfg.hip_kd
        pitch, knee_angles = self.timing.hip_state(s)
        hips = [
            new_command((self.postures.upright_hip(qk) - pitch, 0.0, 0.0, hip_kp, hip_kd, math.inf, 0.0))
            for qk in knee_angles
        ]
        knee = torque_command(-push)
        knees = _slew([knee, knee], self._knee_rate)
        self.timing.push_sent.append(push)
        if push == 0.0 and t > dt:
            self._released = True
        rate = 0.5 * (s.dq_knee[0] + s.dq_knee[1]) * -jac  # m/s, leg extension rate
        t0 = plan.flight.liftoff(self, s, t, length, rate, self._released)
        if t0 is not None:
            self.events["liftoff"] = t0
            self.phase = FLIGHT
            # The flight reference starts from the measured state (read at reference(t)).
            plan.flight.start(self, s, self.leg_length(s) if self.cut_lead else length, rate, t0)
            return self._flight(s)
        # Wheels free in push-off: balance torques here would spin the wheels against the
        # ground while the calves swing, and the friction they need lifts the wheels early.
        return _pack(hips, knees, _FREE_WHEELS)

    @staticmethod
    def _falling(s: State) -> bool:
        """The body coming down (whatever the flight law's tuck): a wheel on the ground then
        is the landing, not a strike just after lift-off."""
        return s.base_vz < 0.0

    def _flight(self, s: State) -> Commands:
        plan, force = self.jump_plan, self.cfg.touchdown_force
        hips, knees, length = plan.flight.step(self, s)
        knees = _slew(knees, self._knee_rate)
        if (s.wheel_force[0] > force or s.wheel_force[1] > force) and (
            plan.flight.apex_seen or self._falling(s)
        ):
            if not plan.flight.apex_seen:  # a short fall: the ground came before the tuck ended
                plan.flight.apex_seen = True
                self.events.setdefault("apex", s.t)
            self.events["touchdown"] = s.t
            self.phase = LANDING
            self.wheels.anchor(s)
            return plan.landing.touchdown(self, s, length)
        return _pack(hips, knees, self.wheels.spin(s))


__all__ = [
    "ACTUATORS",
    "Commands",
    "DriveCommand",
    "FLIGHT",
    "LANDING",
    "PHASE_NAMES",
    "PUSH",
    "STANCE",
    "CommandTiming",
    "CompliantLanding",
    "Controller",
    "ControllerConfig",
    "FlightLaw",
    "HeightTrajectory",
    "JumpPlan",
    "LandingLaw",
    "LegLoad",
    "PostureTable",
    "PushProfile",
    "SmoothTuckFlight",
    "State",
    "StiffTuckFlight",
    "WheelBalance",
    "posture_table",
]
