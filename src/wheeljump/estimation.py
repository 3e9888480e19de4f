"""What the controller knows beyond its sensors: the legs' load, and the state a command meets.

:class:`LegLoad` is the weight each leg carries and the knee's reduced mass (from the spec).
:class:`CommandTiming` is the drives' known delay and lag (``[actuators] motor_delay``,
``torque_time_constant``): when a command sent now acts, and the push-off state predicted to
then. With no delay and no lag the predictions are the measured state. No MuJoCo here.
"""

from __future__ import annotations

from collections import deque
from typing import TYPE_CHECKING

from wheeljump import kinematics
from wheeljump.robot import RobotSpec

if TYPE_CHECKING:
    from wheeljump.controller import State


class LegLoad:
    """What each leg carries: the weight above its axle and the knee's reduced mass."""

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        lg, wh = spec.leg, spec.wheel
        # Weight each leg carries above its axle (N): everything but wheel, axle mass and calf.
        self.weight = (spec.total_mass - 2 * (wh.mass + wh.axle_mass + lg.calf_mass)) * spec.gravity / 2
        lower = lg.calf_mass + wh.mass + wh.axle_mass  # kg below the knee, per leg
        upper = (spec.total_mass - 2 * lower) / 2  # kg above it, per leg
        self.reduced_mass = upper * lower / (upper + lower)  # kg

    def gravity_knee_torque(self, q_knee: float) -> float:
        """Knee torque that carries the robot's weight statically (N·m, negative)."""
        return self.weight * kinematics.dlength_dknee(self.spec, q_knee)


class CommandTiming:
    """The drives' known delay: what a command sent now meets when it acts.

    A command acts from ``command_delay`` s after it is sent; a torque cut's effect lasts
    ``cut_lead`` s more (the delay and the lag's time constant). The push-off reads the
    state predicted to then, including the push torques still queued in the drives.
    """

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        self.dt = spec.sim.timestep  # s, control period
        self.command_delay = spec.delay_steps * self.dt  # s
        self.cut_lead = self.command_delay + spec.actuators.torque_time_constant  # s
        # N·m, the push torques sent in the last delay + 1 steps, oldest first (the last one
        # applied, then those still queued in the drives)
        self.push_sent: deque[float] = deque(maxlen=spec.delay_steps + 1)
        self._prev_vz = 0.0  # m/s, body vertical speed of the last step

    def vertical_acceleration(self, s: State) -> float:
        """Body vertical acceleration (m/s², from the last step's speed); call once a step."""
        az = (s.base_vz - self._prev_vz) / self.dt
        self._prev_vz = s.base_vz
        return az

    def reference(self, t: float) -> float:
        """The time (s) a reference should be read at for a command sent at ``t``: when the
        command will act (``t + command_delay``)."""
        return t + self.command_delay

    def start_push(self, torque: float) -> None:
        """A push starts from ``torque`` (N·m, the push torque already applied and queued)."""
        self.push_sent.extend([torque] * (self.spec.delay_steps + 1))

    def queued_speed_gain(self, q_knee: float) -> float:
        """Body speed (m/s) the push torques queued in the drives add beyond the measured
        acceleration: their excess over the last applied one, two knees on the lifted mass."""
        sent = self.push_sent
        if len(sent) < 2:
            return 0.0
        last = sent[0]
        excess = sum(sent) - len(sent) * last  # N·m, summed over the queued steps
        jac = -kinematics.dlength_dknee(self.spec, q_knee)  # m/rad
        return 2.0 * excess / (jac * self.spec.lifted_mass) * self.dt

    def push_state(self, s: State, az: float) -> tuple[float, float]:
        """(mean knee angle rad, body vertical speed m/s) when a push command acts,
        ``cut_lead`` s ahead (the measured ones without delay or lag)."""
        q_knee = 0.5 * (s.q_knee[0] + s.q_knee[1])
        lead = self.cut_lead
        if not lead:
            return q_knee, s.base_vz
        q_knee += 0.5 * (s.dq_knee[0] + s.dq_knee[1]) * lead
        return q_knee, s.base_vz + az * lead + self.queued_speed_gain(q_knee)

    def hip_state(self, s: State) -> tuple[float, list[float]]:
        """(pitch rad, knee angles rad) predicted to when a command sent now acts."""
        delay = self.command_delay
        if not delay:
            return s.pitch, list(s.q_knee)
        knees = [qk + dqk * delay for qk, dqk in zip(s.q_knee, s.dq_knee, strict=True)]
        return s.pitch + s.pitch_rate * delay, knees
