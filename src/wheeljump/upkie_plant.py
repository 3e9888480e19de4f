"""Upkie's own gym environment (``upkie.envs.UpkieServos``) as a :class:`~wheeljump.plant.Plant`.

The controller runs unchanged on another robot model and another simulator: the env of
Upkie's project (https://github.com/upkie/upkie, 13.1.0) over any of its backends, PyBullet
headless by default (``upkie.envs.backends.PyBulletBackend``, the URDF of
``upkie_description``). One control period is one env step (``1 / frequency`` s; the PyBullet
backend runs its physics at 1 kHz substeps, so the frequency divides 1000 Hz: 1000 or 200).
``upkie`` and ``pybullet`` are optional (``pip install 'wheeljump[upkie]'``) and imported when
a plant is made.

What the controller reads (:meth:`UpkiePlant.read`) comes from the env's observation alone,
as on the real robot's spine: the IMU's orientation, gyro and accelerometer, the servos'
positions, velocities and torques. What it sends (:meth:`UpkiePlant.drive`) are the moteus
servo commands of the env, one per joint: position, velocity, feed-forward torque, gain
scales of the servo's own PD gains, and the torque limit. The servo computes
``clamp(ff + kp kp_scale (q* - q) + kd kd_scale (dq* - dq))`` at every 1 ms substep.

The conventions of Upkie's model and their checks are :mod:`wheeljump.upkie_model`'s; the
servo actions, :mod:`wheeljump.upkie_servos`'.

Ground truth (:meth:`UpkiePlant.truth`) is read from PyBullet itself (only for the recorder
and the metrics), so it needs the PyBullet backend; a plant on another backend (the real
robot's spine) has no truth. The counters :attr:`UpkiePlant.non_wheel_contacts` and
:attr:`UpkiePlant.joint_stop_steps` count the control periods at which a link other than a
wheel touched the floor, and at which a hip or knee was within :data:`JOINT_STOP_MARGIN` of
its URDF limit; :attr:`UpkiePlant.clamped_commands` those at which a command was beyond the
env's bounds. (Upkie's PyBullet backend loads the URDF's tyre cylinders as PyBullet makes
them by default, convex meshes, with the URDF's soft tyre contact: 30000 N/m, 1000 N·s/m.)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from wheeljump import upkie_model as um
from wheeljump.commands import ACTUATORS
from wheeljump.drive import DriveCommand
from wheeljump.errors import InputError
from wheeljump.plant import Truth
from wheeljump.robot import RobotSpec
from wheeljump.scene import FLAT
from wheeljump.sensors import State
from wheeljump.upkie_model import JOINT_SIGNS, MISSING_EXTRA, measured_joint_signs
from wheeljump.upkie_servos import ServoCommands


def _period(spec: RobotSpec, frequency: float | None) -> float:
    """Hz, the control frequency (by default the spec's ``1 / [sim] timestep``), checked."""
    frequency = 1.0 / spec.sim.timestep if frequency is None else float(frequency)
    substeps = um.PHYSICS_STEP * frequency
    if frequency <= 0 or abs(1.0 / substeps - round(1.0 / substeps)) > 1e-9 or substeps > 1:
        raise InputError(
            f"the Upkie plant runs at 1000 Hz / a whole number (1000, 200), not {frequency:g} Hz"
        )
    if abs(spec.sim.timestep * frequency - 1.0) > 1e-9:
        raise InputError(
            f"the Upkie plant runs at {frequency:g} Hz but the spec's [sim] timestep is "
            f"{spec.sim.timestep:g} s; set it to {1.0 / frequency:g}"
        )
    return frequency


def _bullet_model(pybullet: Any, backend: Any) -> um.BulletModel:
    """PyBullet's robot of upkie 13.1.0's PyBullet backend, its joint signs and IMU checked.
    The backend keeps its client id in ``_bullet`` and calls pybullet without it (the default
    client): one backend per process at a time."""
    if backend._bullet != 0:
        raise InputError("the Upkie plant needs PyBullet's default client: close the other plant first")
    floor = um.floor_id(pybullet, backend._bullet, backend.robot_id)
    model = um.BulletModel(pybullet, backend._bullet, backend.robot_id, floor)
    signs = measured_joint_signs(model)
    if signs != JOINT_SIGNS:
        raise ValueError(f"Upkie's model has joint signs {signs}, not the plant's {JOINT_SIGNS}")
    imu = model.imu_in_base()
    if not np.allclose(imu, um.IMU_IN_BASE, atol=um.AXIS_TOLERANCE):
        raise ValueError(
            f"Upkie's IMU is turned {np.round(imu, 4).tolist()} in the base, not {um.IMU_IN_BASE}"
        )
    return model


def _env(upkie: Any, backend: Any, frequency: float, max_gain_scale: float) -> tuple[Any, Any]:
    """The backend (by default a headless PyBullet one at ``frequency``, Hz) and Upkie's servo
    env on it."""
    if backend is None:
        from upkie.envs.backends.pybullet_backend import PyBulletBackend

        backend = PyBulletBackend(dt=1.0 / frequency, gui=False)
    env = upkie.envs.UpkieServos(
        backend=backend, frequency=frequency, regulate_frequency=False, max_gain_scale=max_gain_scale
    )
    return backend, env


def _servos(
    spec: RobotSpec, env: Any, backend: Any, gains: tuple[float | None, float | None], max_gain_scale: float
) -> ServoCommands:
    """The servo actions of ``env``: the spec's torque limits, the servos' own gains (``gains``,
    by default the backend's ``torque_control_kp`` and ``_kd``), the env's bounds (its URDF's)."""
    kp, kd = gains
    limits = {joint.name: joint.limit for joint in env.model.joints}
    lim = [limits[name] for name in ACTUATORS]
    return ServoCommands(
        [JOINT_SIGNS[name] for name in ACTUATORS],
        [spec.actuators.torque_speed(name.split("_", 1)[1]).peak_torque for name in ACTUATORS],
        float(getattr(backend, "torque_control_kp", math.nan) if kp is None else kp),
        float(getattr(backend, "torque_control_kd", math.nan) if kd is None else kd),
        max_gain_scale,
        [((r.lower, r.upper), (-r.velocity, r.velocity), (-r.effort, r.effort)) for r in lim],
        env.get_neutral_action(),
    )


class UpkiePlant:
    """Upkie's gym env driven by our controller: a :class:`~wheeljump.plant.Plant`.

    Args:
        spec: the robot the plant stands for (our spec of Upkie: its mass gives the recorded
            weight, its torque limits each servo's ``maximum_torque``); its ``[sim] timestep``
            is the controller's period and must be ``1 / frequency``.
        frequency: the control frequency (Hz; by default ``1 / spec.sim.timestep``), 1000 or
            200 (a whole number of the backend's 1 ms physics steps).
        backend: an upkie backend (by default a headless PyBullet one at the frequency).
        servo_kp, servo_kd: the servos' own gains (N·m/rad, N·m·s/rad) the scales multiply
            (by default the backend's ``torque_control_kp`` and ``_kd``: 20 and 1 on PyBullet).
        max_gain_scale: the env's largest gain scale (< 10).

    Raises InputError where ``upkie`` or ``pybullet`` is missing, the frequency is not one a
    backend runs, or the spec's timestep is not the period.
    """

    def __init__(
        self,
        spec: RobotSpec,
        frequency: float | None = None,
        backend: Any = None,
        servo_kp: float | None = None,
        servo_kd: float | None = None,
        max_gain_scale: float = um.MAX_GAIN_SCALE,
    ) -> None:
        upkie, pybullet = um._import_upkie()
        self.frequency = _period(spec, frequency)  # Hz
        self.spec, self.scene = spec, FLAT
        self.timestep = 1.0 / self.frequency  # s, one control period: one env step
        self.backend, self.env = _env(upkie, backend, self.frequency, max_gain_scale)
        self._pybullet, self.signs = pybullet, [JOINT_SIGNS[n] for n in ACTUATORS]
        self.gravity = spec.gravity  # m/s^2, what the env's accelerometer removed
        self.model: um.BulletModel | None = None  # PyBullet's robot, for the truth (None on other backends)
        if hasattr(self.backend, "robot_id") and hasattr(self.backend, "_bullet"):
            self.model = _bullet_model(pybullet, self.backend)
            self.tyre_radius, self.tyre_width = um.tyre_size(self.env.model.urdf_path)  # m
        self.servos = _servos(spec, self.env, self.backend, (servo_kp, servo_kd), max_gain_scale)
        # control periods at which a command left the env's bounds, at which a link but a wheel
        # touched the floor, and at which a hip or knee was at its URDF stop
        self.clamped_commands = self.non_wheel_contacts = self.joint_stop_steps = self._steps = 0
        self._spine: dict[str, Any] = {}  # the env's last observation (the backend's float64 dict)
        self._state = State()
        self._read_truth: tuple[Any, ...] = ()  # the truth's columns of the last read

    @property
    def time(self) -> float:
        """s, the plant's clock (0 at :meth:`reset`)."""
        return self._steps * self.timestep

    def close(self) -> None:
        """Close the env and its backend (PyBullet's client)."""
        self.env.close()

    def reset(self, length: float, held: RobotSpec | None = None) -> None:
        """The env's reset (to its ``init_state``, set first) into the posture ``held``'s
        controller holds at leg length ``length`` (m; by default this spec's): body upright,
        axles at x = 0, the tyres on the floor by the URDF's own kinematics, at rest. Other
        backends (a real robot) ignore it. PyBullet keeps some solver state across resets
        (a jump's error -50.70 % instead of -50.67 % on bench/sim_to_sim.py's diagnostic):
        one fresh plant an episode for reproducible figures."""
        from upkie.utils.robot_state import RobotState

        q = um.posture(self.spec if held is None else held, length)
        position = np.array([0.0, 0.0, 0.6])  # m, upkie's default start, for other backends
        if self.model is not None:
            position = um.standing_base(self.model, q, self.tyre_radius)
        self.env.init_state = RobotState(joint_configuration=q, position_base_in_world=position)
        _, info = self.env.reset()
        self._spine, self._steps = info["spine_observation"], 0
        self.non_wheel_contacts = self.joint_stop_steps = self.clamped_commands = 0
        self.servos.stop()
        self.push(0.0)

    def floor_clearance(self, length: float, held: RobotSpec | None = None) -> tuple[float, str]:
        """(m, link) the lowest link but the wheels above the tyres' lowest point in the posture
        of :meth:`reset` (:func:`upkie_model.floor_gap`); moves the robot: reset after it."""
        if self.model is None:
            raise InputError("the Upkie plant measures its floor clearance only on PyBullet")
        base = um.standing_base(
            self.model, um.posture(self.spec if held is None else held, length), self.tyre_radius
        )
        return um.floor_gap(self.model, base)

    def read(self) -> State:
        """The controller's view now, from the env's observation alone (IMU, servos), in ours."""
        obs, st, signs = self._spine, self._state, self.signs
        st.t = self.time
        st.pitch, st.yaw, st.pitch_rate, st.yaw_rate, st.imu_acceleration = um.imu_reading(
            obs["imu"], self.gravity
        )
        servo = obs["servo"]
        pos = [s * servo[name]["position"] for s, name in zip(signs, ACTUATORS, strict=True)]
        vel = [s * servo[name]["velocity"] for s, name in zip(signs, ACTUATORS, strict=True)]
        tau = self._servo_torques()
        st.q_hip, st.q_knee, st.q_wheel = (pos[0], pos[3]), (pos[1], pos[4]), (pos[2], pos[5])
        st.dq_hip, st.dq_knee, st.dq_wheel = (vel[0], vel[3]), (vel[1], vel[4]), (vel[2], vel[5])
        st.hip_torque, st.knee_torque = (tau[0], tau[3]), (tau[1], tau[4])
        if self.model is not None:
            self._read_truth = um.truth_at_read(self.model, self.signs)
        return st

    def _servo_torques(self) -> list[float]:
        """N·m, each servo's torque over the last period (ours); none before the first step after a
        reset (the backend's reset keeps reporting the previous episode's last torques)."""
        servo = self._spine["servo"]
        return [
            s * servo[n]["torque"] if self._steps else 0.0 for s, n in zip(self.signs, ACTUATORS, strict=True)
        ]

    def drive(self, commands: Sequence[DriveCommand]) -> None:
        """Each servo's command for the coming period (:class:`ServoCommands`, on the last
        read's encoders); a period with one clamped to the env's bounds counts."""
        st = self._state
        q = (st.q_hip[0], st.q_knee[0], st.q_wheel[0], st.q_hip[1], st.q_knee[1], st.q_wheel[1])
        dq = (st.dq_hip[0], st.dq_knee[0], st.dq_wheel[0], st.dq_hip[1], st.dq_knee[1], st.dq_wheel[1])
        if self.servos.set(commands, q, dq, self.timestep):
            self.clamped_commands += 1

    def push(self, force: float) -> None:
        """Push the body along +x with ``force`` (N) until changed (:func:`upkie_model.push_body`)."""
        um.push_body(self.backend, force)

    def step(self) -> None:
        """One env step (one control period), then the counters of floor contacts and stops."""
        _, _, _, _, info = self.env.step(self.servos.action)
        self._spine = info["spine_observation"]
        self._steps += 1
        if self.model is not None:
            self.non_wheel_contacts += um.off_wheels_on_floor(self.model)
            self.joint_stop_steps += um.at_a_stop(self.model)

    def fault(self) -> str | None:
        """None unless PyBullet's state is no longer finite (other backends: None)."""
        return None if self.model is None or um.state_finite(self.model) else "non-finite state"

    def truth(self) -> Truth:
        """The ground truth of the period just stepped, from PyBullet (:func:`upkie_model.truth`);
        an InputError on another backend (no truth to read)."""
        if self.model is None:
            raise InputError("the Upkie plant has ground truth only on PyBullet")
        return um.truth(
            self.model, self.time, self._read_truth, self._servo_torques(), self.tyre_radius, self.tyre_width
        )


__all__ = ["JOINT_SIGNS", "MISSING_EXTRA", "UpkiePlant", "measured_joint_signs"]
