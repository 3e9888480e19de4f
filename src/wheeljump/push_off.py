"""The push-off law: the plan's knee torque profile until the flight law calls the lift-off. No MuJoCo.

Each step, :class:`PushOff` reads the state its command will meet (``cut_lead`` s ahead:
the drives' known delay and lag, :class:`~wheeljump.estimation.CommandTiming`), asks the
plan's :class:`~wheeljump.profiles.PushProfile` for the knee torque, holds the hips so that
the hip->axle line stays vertical under the CoM with the body upright (the squat constraint,
as a function of the knee angle, with its rate as the hips' velocity reference), leaves the
wheels free, and asks the plan's flight law whether the push ends. It returns the commands
and what it observed (the speed cut, the push's momentum share, the lift-off) as a
:class:`~wheeljump.commands.LawOutput`; the profile and the push's own record (the torques it
sent, the CoM's momentum) are its state.

Model error: the take-off cut of a plan that knows its nominal robot's momentum per unit
of body speed (``JumpPlan.cut_share``) scales the body speed by this robot's over the
nominal one's (the ground's impulse over the weight measured standing,
:class:`~wheeljump.estimation.PushMomentum`), so heavier legs or a lighter body push on to
the nominal robot's momentum.
"""

from __future__ import annotations

import math
from collections import deque
from functools import lru_cache
from typing import TYPE_CHECKING

from wheeljump import joint_gains, kinematics
from wheeljump.commands import FREE_WHEELS, LawOutput, Liftoff, pack_commands, slewed
from wheeljump.drive import new_command, torque_command
from wheeljump.estimation import PushMomentum
from wheeljump.profiles import cut_threshold, release_duration

if TYPE_CHECKING:
    from wheeljump.laws import LawContext
    from wheeljump.robot import RobotSpec
    from wheeljump.sensors import State

CUT_SHARE_SPEED = 0.5  # of the cut's body speed: where the push's momentum share is measured


@lru_cache(maxsize=64)
def leg_angle_share(spec: RobotSpec) -> float:
    """The share of the body's pitch the push's hips turn the legs back by (0..1).

    With the wheels free nothing but the hips acts on the body in the push. Turning the legs
    back by the body's whole pitch keeps the hip->axle line at its angle in the world (the
    share 1, the law of the reference robot, whose body is heavy against its legs); what the
    hips do to the legs they do to the body too, so where the legs are heavy against the body
    that swings it over. So the share is this robot's ratio of the body's pitch inertia about
    the hips to both legs' at the deepest squat, over the reference robot's, at most 1: a
    light body on heavy legs keeps the legs on its posture instead."""

    def ratio(s: RobotSpec) -> float:
        return joint_gains.body_inertia_about_hip(s) / joint_gains.legs_inertia_about_hip(s, s.leg.min_length)

    return min(1.0, ratio(spec) / ratio(joint_gains.REFERENCE))


class PushOff:
    """The push of one jump (:meth:`start` resets it): knee torque from the plan's profile,
    hips under the CoM, wheels free.

    Wheels free in push-off: balance torques here would spin the wheels against the ground
    while the calves swing, and the friction they need lifts the wheels early.
    """

    def __init__(self) -> None:
        self._sent: deque[float] = deque()  # N·m, the push torques sent (CommandTiming.push_queue)
        self._momentum: PushMomentum | None = None  # the CoM's speed from the ground's impulse
        # The push's momentum per unit of body speed: the CoM's speed (estimation.PushMomentum)
        # plus what the release would add, over the body's speed, measured once when the body
        # reaches CUT_SHARE_SPEED of the cut's speed (the legs' masses moving, the cut ahead)
        self._cut_share: float | None = None
        self._released = False  # the push torque reached zero
        self._cut_seen = False  # the profile's speed cut reported
        self._knee_rate = math.inf  # N·m/s, the knee slew limit of the push's commands

    def start(self, c: LawContext, s: State) -> None:
        """Begin the push of ``c.jump_plan`` at ``s`` (the robot holding the squat posture):
        the profile reset from the knees' holding torque."""
        plan = c.jump_plan
        q_knee = 0.5 * (s.q_knee[0] + s.q_knee[1])
        plan.profile.reset(-c.gravity_knee_torque(q_knee))
        self._sent = c.timing.push_queue(-c.gravity_knee_torque(q_knee))
        self._momentum = PushMomentum(c.weight.measured(), c.spec.gravity)
        self._cut_share = None
        self._released = False
        self._cut_seen = False
        lim = c.cfg.knee_torque_rate_limit
        self._knee_rate = lim if lim is not None and plan.flight.slew_limited else math.inf

    def step(self, c: LawContext, s: State, az: float) -> LawOutput:
        """The push's commands at ``s``, the body's measured vertical acceleration ``az``
        (m/s^2, :meth:`~wheeljump.estimation.CommandTiming.vertical_acceleration`)."""
        plan, dt = c.jump_plan, c.dt
        t = s.t - c.push_start
        # The push acts cut_lead s late: the profile and the lift-off read the state then.
        q_knee, vz = c.timing.push_state(s, c.estimate.body_vz, az, self._sent)
        # The CoM's speed (the ground's impulse), predicted alike, with what the release
        # would still add if cut now (a minimum-jerk ramp's mean is half its height)
        momentum = self._momentum
        assert momentum is not None, "start() begins the push"
        last = abs(self._sent[-1]) if self._sent else 0.0  # N·m
        # The ground force is the estimate's of force_age s ago: predicted that much further
        com_speed = momentum.step(sum(c.estimate.wheel_force), dt, c.cut_lead + c.estimate.force_age)
        com_speed += 0.5 * release_duration(plan.profile, last) * momentum.acceleration
        threshold = cut_threshold(plan.profile)  # m/s (None: no cut)
        measured = None
        if self._cut_share is None and threshold is not None and vz >= CUT_SHARE_SPEED * threshold > 0.0:
            self._cut_share = measured = com_speed / vz  # measured once, on the way to the cut
        if plan.cut_share is not None and self._cut_share is not None:
            # The cut on the momentum: a robot that carries less of it per unit of body speed
            # than the nominal one (its legs heavier, its body lighter) pushes on to a higher
            # body speed. On the nominal robot the factor is exactly 1.
            gain = self._cut_share / plan.cut_share
            vz, az = vz * gain, az * gain
        length = kinematics.leg_length(c.spec, q_knee)
        jac = -kinematics.dlength_dknee(c.spec, q_knee)
        push = plan.profile.torque(t, vz, az, length, jac, dt)
        events: tuple[tuple[str, float], ...] = ()
        if not self._cut_seen:
            t_cut = plan.profile.cut_time()
            if t_cut is not None:
                self._cut_seen = True
                events = (("speed_cut", c.push_start + t_cut),)
        # Hips hold the hip->axle line under the CoM for the measured knee angle (predicted
        # to when the command acts), turned back by the robot's share of the body's pitch.
        # That posture moves at several rad/s as the knees extend: its rate is the hips'
        # velocity reference, or their damping would hold the legs back against it.
        hip_kp, hip_kd = c.cfg.hip_kp, c.cfg.hip_kd
        pitch, knee_angles = c.timing.hip_state(s)
        share = leg_angle_share(c.spec)
        back, back_rate = share * pitch, share * s.pitch_rate  # rad, rad/s
        up, slope = c.postures.upright_hip, c.postures.upright_hip_slope
        hips = [
            new_command((up(qk) - back, slope(qk) * dqk - back_rate, 0.0, hip_kp, hip_kd, math.inf, 0.0))
            for qk, dqk in zip(knee_angles, s.dq_knee, strict=True)
        ]
        knee = torque_command(-push)
        knees = slewed([knee, knee], self._knee_rate)
        self._sent.append(push)
        if push == 0.0 and t > dt:
            self._released = True
        rate = 0.5 * (s.dq_knee[0] + s.dq_knee[1]) * -jac  # m/s, leg extension rate
        t0 = plan.flight.liftoff(c, s, t, length, rate, self._released)
        liftoff = None
        if t0 is not None:  # the flight reference starts from the measured state (read at reference(t))
            liftoff = Liftoff(t0, c.leg_length(s) if c.cut_lead else length, rate)
        commands = pack_commands(hips, knees, FREE_WHEELS)
        return LawOutput(commands, events, cut_share=measured, liftoff=liftoff)


__all__ = ["CUT_SHARE_SPEED", "PushOff"]
