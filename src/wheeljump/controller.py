"""The jump phase machine: a state snapshot in, six drive commands out. No MuJoCo here.

Phases (:data:`wheeljump.trajectory.PHASE_NAMES`): STANCE (balance on the
wheels, leg height tracked along smooth minimum-jerk trajectories; the squat to
the take-off posture is a STANCE height change) -> PUSH (knee torque from the
plan's push profile, :mod:`push_off`, until the plan's flight law calls the
lift-off) -> FLIGHT (the plan's flight law, :mod:`flight`: the legs tuck, then
re-extend for landing) -> LANDING (the plan's landing law, :mod:`landing`:
compliant legs, balance on the wheels, then back up to the stance height). When
to squat, push and call the jump landed is the :mod:`sequencer`'s job.

The laws return their commands and what they observed as values
(:class:`~wheeljump.commands.LawOutput`); the controller owns its state (the phase,
the leg height target, the events, the estimates, the flight's apex predictions) and
applies them. What a law may read of it is :class:`~wheeljump.laws.LawContext`.

Hips in push-off: they hold the hip->axle line vertical under the CoM (the
squat constraint, as a function of the measured knee angle), with the body
upright. This keeps the push vertical, so the 1-D W-JBD model applies and the
landing posture is repeatable, at the cost of a small hip torque (a few N·m).
In flight the legs keep the same posture relative to the body.

Commands: each step gives one :class:`~wheeljump.drive.DriveCommand` per joint
(ordered like :data:`~wheeljump.commands.ACTUATORS`): position, velocity,
feed-forward torque, kp and kd for the hips and knees (the joint drives run the
PD loop on the joint's current state, :mod:`drive`), a pure torque for the
wheels. The knee commands of push-off and flight carry the plan's slew limit,
which the drives apply.

Known drive delay (the spec's ``motor_delay`` and ``torque_time_constant``): a
command sent at ``t`` acts from ``t + command_delay``. Every phase is designed
for it: the leg references (squat, tuck, landing) are sent ``command_delay``
ahead; the balance is the delay-aware LQR of :mod:`balance` on the pending
wheel commands (:mod:`wheel_balance`); the take-off cut reads the body speed
predicted ``cut_lead`` ahead from the measured acceleration. Without delay and
lag every one of these is exactly the controller of a direct-torque robot.

Model error: the take-off cut of a plan that knows its nominal robot's momentum
per unit of body speed (``JumpPlan.cut_share``) scales the body speed by this
robot's over the nominal one's (:mod:`push_off`); the flight trims its tuck to the
plan's nominal apex; the soft landing's stop carries the weight measured standing.

What the sensors do not give, the body's vertical speed and each wheel's ground force, the
controller's estimator (:class:`~wheeljump.state_estimation.StateEstimator`) makes from them
each step first; the laws read them as :attr:`Controller.estimate`, compared with the
:class:`~wheeljump.contact.ContactThresholds` (the config's shares of the weight).

Contact events (:class:`~wheeljump.contact.ContactEvents`): each step's estimated wheel forces
extend the wheels' contact spells (:class:`~wheeljump.contact.ContactSpells`), and the
lift-off, the touchdown and a hop are read from them together with the leg's and the body's
state, never from the forces of one instant alone:

- lift-off: the flight law calls it (:class:`~wheeljump.flight.TakeOff`: the wheels off the
  ground since an instant in the push, the body rising, the leg longer than at the push
  start) at that first instant, and the flight starts in the step it is seen: a push still
  extending the leg after the wheels left would drive them back into the ground. One called
  at the first instant of the wheels' spell off the ground is then confirmed over
  ``contact_dwell_time`` from that instant, the flight law flying meanwhile: a wheel back on
  the ground within it (a bounce in the push) withdraws the lift-off (its event removed) and
  the push goes on in that step, its profile where its time since the push start puts it.
  A clean take-off's wheels stay off far longer: its lift-off and its flight are unchanged.
- touchdown: a wheel's force above the touchdown threshold while the body comes down onto it is
  the touchdown as soon as a second estimate confirms it (``touchdown_confirm_time``; its
  instant the first's; a bounce after it is the landing law's); after the
  apex with the body not coming down, the force must stay above it for
  ``contact_dwell_time`` (the flight law flying on meanwhile), the touchdown being the
  spell's first instant since the apex.
- hop: both wheels off the ground for ``contact_dwell_time`` before the push, after they
  were on it (in the stance, or in a spell the push started in), is the event ``hop`` at
  the spell's first instant; the commands do not change (the sequencer pushes no more and
  ends the episode, :mod:`sequencer`), and the hop is no lift-off.

Sign conventions (see :mod:`kinematics`): pushing the ground away takes a
negative knee torque.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from wheeljump import hip_design, joint_gains, robot_limits
from wheeljump.commands import ACTUATORS, Commands, LawOutput, pack_commands
from wheeljump.contact import ContactEvents, ContactThresholds, airborne
from wheeljump.estimation import ApexEstimate, CommandTiming, LegLoad, WeightEstimate
from wheeljump.jump_plan import ControllerConfig, JumpPlan, stance_of
from wheeljump.leg_commands import LegCommands
from wheeljump.postures import HeightTrajectory, posture_table
from wheeljump.push_off import PushOff
from wheeljump.robot import RobotSpec
from wheeljump.sensors import State
from wheeljump.state_estimation import Estimate, Estimator, StateEstimator
from wheeljump.trajectory import FLIGHT, LANDING, PUSH, STANCE
from wheeljump.wheel_balance import WheelBalance

if TYPE_CHECKING:
    pass


class Controller:
    """Balance, height control and the jump phase machine; the context its laws read.

    Its public attributes are its state; each step runs the law of the phase and applies what
    the law returns (:meth:`_apply`). What a law may read is :class:`~wheeljump.laws.LawContext`.
    """

    def __init__(
        self, spec: RobotSpec, cfg: ControllerConfig = ControllerConfig(), estimator: Estimator | None = None
    ) -> None:
        robot_limits.check(spec)  # its drives carry it standing and hold it leaning
        cfg = hip_design.stabilised(spec, joint_gains.designed(spec, cfg))  # from the robot's inertia
        self.spec, self.cfg = spec, cfg
        self.estimator = StateEstimator(spec) if estimator is None else estimator  # body vz, forces
        self.estimate: Estimate = self.estimator.estimate
        self.thresholds = ContactThresholds.of(spec, cfg)  # N, a wheel off / on the ground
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
        self.legs = LegCommands(spec, cfg, self.postures, self.load, self.wheels)
        self.leg_length, self.leg_rate = self.legs.leg_length, self.legs.leg_rate  # m, m/s
        self.joint_commands, self.stance = self.legs.joint_commands, self.legs.stance
        self.phase = STANCE
        self.stance_length = stance_of(spec, cfg)  # m
        self.height = HeightTrajectory(self.stance_length, self.stance_length, 0.0, 1.0)
        self.plan: JumpPlan | None = None  # set at push start
        self.events: dict[str, float] = {}  # s: push_start, speed_cut, liftoff, apex, ...
        self.push_start = 0.0  # s
        self.apex_estimate = ApexEstimate(spec)  # the CoM's flight, measured from push start on
        self.predicted_apex: float | None = None  # m, the wheels' apex the flight law predicted
        self.apex_track: list[tuple[float, float]] = []  # (s after lift-off, m): later predictions
        self.cut_share: float | None = None  # the push's momentum per unit of body speed (push_off)
        self._push = PushOff()  # the push-off law of the plan's profile
        self._apex_seen = False  # the apex passed: a wheel on the ground is the touchdown
        self.contact = ContactEvents()  # the lift-off's confirmation, the touchdown, a hop

    # ---- commands -----------------------------------------------------------
    def set_height(self, length: float, t: float, duration: float | None = None) -> None:
        """Move smoothly to leg length ``length`` (m) starting at time ``t`` (s)."""
        self.height = self.height.then(length, t, duration or self.cfg.squat_time)

    def start_push(self, plan: JumpPlan, state: State) -> None:
        """Begin the push-off of ``plan`` now (the robot should hold the squat posture)."""
        self.plan, self.phase, self.push_start = plan, PUSH, state.t
        self._apex_seen = self.contact.both_down = False
        self.apex_estimate = ApexEstimate(self.spec)
        self.apex_estimate.nominal_ratio = plan.push_rate_ratio
        self.predicted_apex, self.apex_track, self.cut_share = None, [], None
        self.estimator.weigh(self.weight.measured())
        self._push.start(self, state)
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

    # ---- the step -----------------------------------------------------------
    def step(self, s: State) -> Commands:
        """Six drive commands for this control step, ordered like :data:`ACTUATORS`."""
        cmds = self._step(s)
        if self.wheels.delay_aware:
            self.wheels.sent(cmds[2].torque + cmds[5].torque)
        return cmds

    def _step(self, s: State) -> Commands:
        est = self.estimate = self.estimator.update(s)
        az = self.timing.vertical_acceleration(est.body_vz)
        self.contact.update(self, s, self.phase, self.push_start, self.events)
        if self.phase == STANCE:
            if self.plan is None:
                self.weight.add(est.legs_load, self.dt)
            if not self.wheels.anchored:  # the position reference at the first step's axle
                self.wheels.anchor(s)
            length, rate = self.height.at(self.reference(s.t))
            return self.stance(s, length, rate, self.cfg.knee_kp, self.cfg.knee_kd)
        if self.phase in (PUSH, FLIGHT):
            self.apex_estimate.add(s.t, est.body_vz, self.leg_length(s), self.leg_rate(s), not airborne(self))
        if self.phase == FLIGHT and self.contact.withdrawn(self.cfg, s):  # a bounce in the push
            self.phase = PUSH
            del self.events["liftoff"]
        if self.phase == PUSH:
            out = self._apply(self._push.step(self, s, az))
            liftoff = out.liftoff
            if liftoff is None:
                return out.commands
            self.phase = FLIGHT
            self.contact.lifted(self.cfg, s, liftoff.time)
            self.jump_plan.flight.start(self, s, liftoff.length, liftoff.rate, liftoff.time)
        if self.phase == FLIGHT:
            return self._flight(s)
        return self._landing(s)

    def _flight(self, s: State) -> Commands:
        plan = self.jump_plan
        out = self._apply(plan.flight.step(self, s))
        apex = self.events["apex"] if self._apex_seen else None  # s
        t_touchdown = self.contact.touchdown(self.cfg, s, self.estimate, apex)
        if t_touchdown is not None:
            if not self._apex_seen:  # a short fall: the ground came before the tuck ended
                self._apex_seen = True
                self.events.setdefault("apex", s.t)
            self.events["touchdown"] = t_touchdown
            self.phase = LANDING
            self.wheels.anchor(s)
            assert out.leg_length is not None, "a flight step gives its leg reference"
            return self._apply(plan.landing.touchdown(self, s, out.leg_length)).commands
        return out.commands

    def _landing(self, s: State) -> Commands:
        cmds = self._apply(self.jump_plan.landing.step(self, s)).commands
        if self.contact.bounced(self):
            # Balance torques in the air only spin the wheels, and their reaction pitches
            # the body over; the wheels keep the ground's speed instead, as in flight.
            cmds = pack_commands([cmds[0], cmds[3]], [cmds[1], cmds[4]], self.wheels.spin(s))
        return cmds

    def _apply(self, out: LawOutput) -> LawOutput:
        """Take what a law observed: its events, the lift-off, the flight's apex predictions,
        the push's momentum share, a new leg height target."""
        for name, t in out.events:
            self.events[name] = t
            self._apex_seen = self._apex_seen or name == "apex"
        if out.liftoff is not None:
            self.events["liftoff"] = out.liftoff.time
        if out.predicted_apex is not None:
            self.predicted_apex = out.predicted_apex
        if out.apex_track is not None:
            self.apex_track.append(out.apex_track)
        if out.cut_share is not None:
            self.cut_share = out.cut_share
        if out.height is not None:
            self.height = out.height
        return out


# ACTUATORS, Commands, ControllerConfig, JumpPlan and State live in commands,
# jump_plan and sensors; they are imported here for the modules that still read them here.
__all__ = [
    "ACTUATORS",
    "Commands",
    "Controller",
    "ControllerConfig",
    "JumpPlan",
    "State",
]
