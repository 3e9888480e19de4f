"""The legs' commands on the squat posture, and the stance that balances on them. No MuJoCo here.

:class:`LegCommands` reads the legs' length and extension rate from the measured knees and
builds the hip and knee drive commands that track the squat posture (the posture table of
:mod:`wheeljump.postures`) at a leg length: the joint PD about the posture, the knees' gravity
feed-forward (:class:`~wheeljump.estimation.LegLoad`) and an optional knee offset on top;
:meth:`LegCommands.stance` adds the wheels' balance (:class:`~wheeljump.wheel_balance.WheelBalance`)
at that posture. It computes from its inputs only: the controller and its laws both call it.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from wheeljump import kinematics
from wheeljump.commands import Commands, pack_commands, slewed
from wheeljump.drive import DriveCommand, new_command

if TYPE_CHECKING:
    from wheeljump.estimation import LegLoad
    from wheeljump.jump_plan import ControllerConfig
    from wheeljump.postures import PostureTable
    from wheeljump.robot import RobotSpec
    from wheeljump.sensors import State
    from wheeljump.wheel_balance import WheelBalance


class LegCommands:
    """The legs' measured length and rate, their commands on the squat posture, the stance."""

    def __init__(
        self,
        spec: RobotSpec,
        cfg: ControllerConfig,
        postures: PostureTable,
        load: LegLoad,
        wheels: WheelBalance,
    ) -> None:
        self.spec, self.cfg, self.postures, self.wheels = spec, cfg, postures, wheels
        self.gravity_knee_torque = load.gravity_knee_torque  # knee angle -> N·m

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
        return pack_commands(hips, slewed(knees, knee_rate), self.wheels.torques(s, length))


__all__ = ["LegCommands"]
