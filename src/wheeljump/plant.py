"""The seam between the controller and what it drives: the :class:`Plant` protocol. No MuJoCo here.

A plant is the robot a controller runs on: a simulator (the MuJoCo model,
:class:`~wheeljump.mujoco_plant.MujocoPlant`), another simulator, or a real robot's
interface. Each control period the episode loop (:func:`wheeljump.sim.run`)

1. reads the plant's sensors (:meth:`Plant.read`: the controller's
   :class:`~wheeljump.controller.State`),
2. sends it the controller's drive commands for the coming period (:meth:`Plant.drive`)
   and any external push on the body (:meth:`Plant.push`),
3. advances it one control period (:meth:`Plant.step`),
4. asks it what the controller does not see: whether it can still be trusted
   (:meth:`Plant.fault`) and its ground truth (:meth:`Plant.truth`, a :class:`Truth`), which
   the recorder (:mod:`wheeljump.recorder`) writes and the metrics judge.

:class:`Disturbance` is what a simulated plant adds between the controller and the physics
(sensor noise, command delay).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple, Protocol, cast, runtime_checkable

from wheeljump.controller import State
from wheeljump.drive import DriveCommand
from wheeljump.robot import RobotSpec
from wheeljump.scene import Scene

Pair = tuple[float, float]  # (left, right)


class Truth(NamedTuple):
    """What a plant is, apart from what its controller sees: one control period's ground truth.

    One field per column of :data:`wheeljump.trajectory.COLUMNS` but ``phase`` (the
    controller's), named and measured as the column is; pairs are (left, right). A row pairs
    the sensors the controller acted on with the state the period ended in: ``pitch``, the
    joint angles and speeds, ``ground_force`` and ``body_vz`` are their values at the read
    that started the period (without the :class:`Disturbance`'s noise); the rest are at its
    end, after :meth:`Plant.step`.
    """

    time: float  # s, at the end of the period
    body_height: float  # m, the body's (base) CoM height
    body_vz: float  # m/s, the body's vertical speed (world)
    body_x: float  # m, the body's CoM x
    pitch: float  # rad, positive tilts the top forward
    wheel_bottom: Pair  # m, the height of each wheel's lowest point
    axle_x: Pair  # m, each axle's x
    hip_angle: Pair  # rad
    knee_angle: Pair  # rad
    knee_speed: Pair  # rad/s
    knee_torque_cmd: Pair  # N·m, the knee drives' demand (after the slew limit, within the torque limit)
    knee_torque: Pair  # N·m, applied by the knee motors over the period
    hip_torque: Pair  # N·m, applied
    wheel_torque: Pair  # N·m, applied
    ground_force: Pair  # N, the normal contact force on each wheel
    scene_force: float  # N, the normal force of contacts with a step's or obstacle's side or edge


#: ``new_truth((time, body_height, ...))``: the :class:`Truth` of all its fields, in order,
#: built in C (the constructor is a Python call); a plant builds one every control period.
new_truth = cast(Callable[[tuple[Any, ...]], Truth], functools.partial(tuple.__new__, Truth))


@dataclass(frozen=True)
class Disturbance:
    """What the plant adds between controller and physics (all zero: none).

    Args:
        motor_delay_steps: command delay steps (1 ms at 1 kHz) the plant's drives add to
            their spec's ``motor_delay`` (a FIFO; the first command fills it). Prefer the
            plant spec's ``[actuators] motor_delay``, which this adds to.
        pitch_rate_noise: std (rad/s) of white Gaussian noise on the measured pitch rate.
        accelerometer_noise: std (m/s^2) of white Gaussian noise on each axis of the IMU's
            accelerometer.
        seed: seed of the noise generator (the same seed, the same noise).
    """

    motor_delay_steps: int = 0
    pitch_rate_noise: float = 0.0
    accelerometer_noise: float = 0.0
    seed: int = 0


@runtime_checkable
class Plant(Protocol):
    """A robot the controller drives, one control period at a time (see the module's text)."""

    @property
    def spec(self) -> RobotSpec:
        """The robot driven (its masses give the recorded weight)."""
        ...

    @property
    def scene(self) -> Scene:
        """The steps and obstacles on its floor."""
        ...

    @property
    def timestep(self) -> float:
        """s, one control period (the recorded trajectory's timestep)."""
        ...

    @property
    def time(self) -> float:
        """s, the plant's clock (0 at :meth:`reset`)."""
        ...

    def reset(self, length: float, held: RobotSpec | None = None) -> None:
        """Stand still, wheels on the floor, body upright, in the posture that ``held``'s
        controller (by default this robot's own) holds at leg length ``length`` (m)."""
        ...

    def read(self) -> State:
        """The robot's sensors now, as the controller sees them (noise included)."""
        ...

    def drive(self, commands: Sequence[DriveCommand]) -> None:
        """Send the drive commands (ordered like :data:`wheeljump.controller.ACTUATORS`) that
        act over the coming period."""
        ...

    def push(self, force: float) -> None:
        """Push the body horizontally with ``force`` (N, +x) from now until changed (0: none)."""
        ...

    def step(self) -> None:
        """Advance one control period."""
        ...

    def fault(self) -> str | None:
        """Why the plant can no longer be trusted after this period (a simulation that blew
        up, a robot's emergency stop), or None; asked after every :meth:`step`."""
        ...

    def truth(self) -> Truth:
        """The ground truth of the period just stepped (see :class:`Truth`)."""
        ...
