"""What the controller sees at one control step: a snapshot of the robot's sensors. No MuJoCo here.

A plant (the simulator, another simulator, a real robot's interface) reads its sensors into a
:class:`State` every control period; the controller turns it into six drive commands
(:mod:`wheeljump.commands`). The snapshot holds what a real wheeled biped measures and
nothing else: the IMU's pitch and yaw, their rates and its accelerometer, the joints'
encoders and the hip and knee drives' measured torques. What a robot has no sensor for, the
body's vertical speed in the world and the wheels' ground forces, the controller estimates
from these (:mod:`wheeljump.state_estimation`); the plant's ground truth reaches only the
recorder and the metrics (:class:`~wheeljump.plant.Truth`).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(slots=True)
class State:
    """What the controller sees at one control step (sensor readings, SI)."""

    t: float = 0.0  # s
    pitch: float = 0.0  # rad, positive tilts the top forward
    pitch_rate: float = 0.0  # rad/s
    yaw: float = 0.0  # rad
    yaw_rate: float = 0.0  # rad/s
    q_hip: tuple[float, float] = (0.0, 0.0)  # rad (left, right)
    dq_hip: tuple[float, float] = (0.0, 0.0)
    q_knee: tuple[float, float] = (0.0, 0.0)
    dq_knee: tuple[float, float] = (0.0, 0.0)
    q_wheel: tuple[float, float] = (0.0, 0.0)
    dq_wheel: tuple[float, float] = (0.0, 0.0)
    # m/s^2, the accelerometer's specific force in the IMU (body) frame (x forward, y left,
    # z up): the acceleration minus gravity, so it reads (0, 0, +g) standing still and ~0 in
    # free fall
    imu_acceleration: tuple[float, float, float] = (0.0, 0.0, 0.0)
    # N·m, the torque each drive applied over the last control period (left, right)
    hip_torque: tuple[float, float] = (0.0, 0.0)
    knee_torque: tuple[float, float] = (0.0, 0.0)


__all__ = ["State"]
