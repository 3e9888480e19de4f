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

Conventions (ours: :mod:`wheeljump.kinematics`; Upkie's: its URDF and the pi3hat's IMU):

- joints: every joint of ours turns about +y (x forward, y left, z up), zero at straight
  legs. Upkie's URDF has the same zero (straight legs) and the same x, y, z for the base,
  but each joint turns about ``(0, 0, -1)`` of its own frame: in the world, +y or -y. The
  sign of each joint is :data:`JOINT_SIGNS` (left hip, left knee and right wheel turn about
  -y); on PyBullet the plant measures them from the model at start and refuses a model
  whose axes differ (:func:`measured_joint_signs`).
- IMU: its frame is the base's turned half a turn about y (:data:`IMU_IN_BASE`, the URDF's
  ``imu_fix`` joint); its orientation is given in the attitude reference frame (x forward,
  y right, z down: :data:`ARS_IN_WORLD`); its ``linear_acceleration`` is the acceleration
  without gravity, so the accelerometer's specific force of :class:`~wheeljump.sensors.State`
  adds gravity back along the measured orientation.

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
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from typing import Any

import numpy as np

from wheeljump import kinematics
from wheeljump.commands import ACTUATORS
from wheeljump.drive import DriveCommand
from wheeljump.errors import InputError
from wheeljump.plant import Truth, new_truth
from wheeljump.robot import RobotSpec
from wheeljump.scene import FLAT
from wheeljump.sensors import State

MISSING_EXTRA = "the Upkie plant needs upkie and pybullet: pip install 'wheeljump[upkie]'"

#: Upkie's joint of each of our joints is ``sign * ours`` (positions, speeds, torques), in
#: :data:`ACTUATORS` order. Measured on upkie_description 2.2.0: the URDF's left hip, left
#: knee and right wheel turn about -y in the world, the others about +y.
JOINT_SIGNS = {
    "left_hip": -1.0,
    "left_knee": -1.0,
    "left_wheel": 1.0,
    "right_hip": 1.0,
    "right_knee": 1.0,
    "right_wheel": -1.0,
}
#: The IMU frame's axes in the base frame (URDF ``imu_fix``: rpy (pi, 0, pi)), rows x, y, z:
#: a vector's base coordinates are ``IMU_IN_BASE @`` its IMU coordinates.
IMU_IN_BASE = np.diag([-1.0, 1.0, -1.0])
#: The attitude reference frame of the IMU's orientation (x forward, y right, z down) in the
#: world (x forward, y left, z up): pi3hat's convention, as upkie's backends report it.
ARS_IN_WORLD = np.diag([1.0, -1.0, -1.0])
#: Upkie's PyBullet physics step (s): its backend substeps every control period at 1 kHz.
PHYSICS_STEP = 0.001
#: The env's largest servo gain scale (its ``max_gain_scale`` must stay below 10): with
#: PyBullet's servo gains of 20 N·m/rad and 1 N·m·s/rad, gains up to 190 and 9.5.
MAX_GAIN_SCALE = 9.5
JOINT_STOP_MARGIN = 0.01  # rad: a hip or knee this close to its URDF limit is at its stop
CLEARANCE_RANGE = 1.0  # m: links farther than this from the floor are not measured
AXIS_TOLERANCE = 1e-6  # a joint axis within this of the world's y is along it
WHEEL_TYRE = "{side}_wheel_tire"  # the URDF link of each tyre (the only link meant to touch the floor)
BODY_LINKS = "base"  # the URDF link the body's links hang from by fixed joints
PUSH_LINK = "torso"  # the URDF link a push acts on (at its CoM, 2 cm above the body group's)
SIDES = ("left", "right")


def _import_upkie() -> tuple[Any, Any]:
    """The modules ``upkie`` and ``pybullet``, or the one-line error naming the extra."""
    try:
        import pybullet
        import upkie.envs  # noqa: F401  (the env and its backends)
    except ImportError:
        raise InputError(MISSING_EXTRA) from None
    import upkie

    return upkie, pybullet


def quaternion_matrix(w: float, x: float, y: float, z: float) -> np.ndarray:
    """The rotation matrix of a unit quaternion ``(w, x, y, z)``."""
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def pitch_yaw(rotation: np.ndarray) -> tuple[float, float]:
    """Pitch (rad, about +y: positive tilts the top forward) and yaw (rad, about +z) of a
    body-to-world rotation, as the MuJoCo plant reads them (z-y-x Euler angles)."""
    pitch = math.asin(max(-1.0, min(1.0, -float(rotation[2, 0]))))
    return pitch, math.atan2(float(rotation[1, 0]), float(rotation[0, 0]))


def tyre_size(urdf_path: str, side: str = "left") -> tuple[float, float]:
    """(radius, width) in m of the collision cylinder of a tyre in Upkie's URDF."""
    root = ET.parse(urdf_path).getroot()
    for link in root.iter("link"):
        if link.get("name") == WHEEL_TYRE.format(side=side):
            cyl = link.find("collision/geometry/cylinder")
            if cyl is not None:
                return float(cyl.get("radius", "nan")), float(cyl.get("length", "nan"))
    raise ValueError(f"no collision cylinder for {WHEEL_TYRE.format(side=side)} in {urdf_path}")


class BulletModel:
    """Upkie's robot in a PyBullet client: its joints, links and masses by URDF name."""

    def __init__(self, pybullet: Any, client: int, robot: int, floor: int) -> None:
        self.p, self.client, self.robot, self.floor = pybullet, client, robot, floor
        p, kw = pybullet, {"physicsClientId": client}
        n = p.getNumJoints(robot, **kw)
        infos = [p.getJointInfo(robot, j, **kw) for j in range(n)]
        self.joint = {info[1].decode(): j for j, info in enumerate(infos)}  # name -> index
        self.link = {info[12].decode(): j for j, info in enumerate(infos)}  # child link -> index
        self.link[BODY_LINKS] = -1
        parent = {j: int(info[16]) for j, info in enumerate(infos)}
        fixed = {j: info[2] == p.JOINT_FIXED for j, info in enumerate(infos)}

        def moves_with(j: int, ancestor: int) -> bool:  # only fixed joints from ancestor to j
            while j != ancestor:
                if j == -1 or not fixed[j]:
                    return False
                j = parent[j]
            return True

        def below(j: int, ancestor: int) -> bool:  # j is ancestor or in its subtree
            while j != -1 and j != ancestor:
                j = parent[j]
            return j == ancestor

        #: link indices of the body group (the links fixed to the base) and of each wheel
        self.body_links = [-1] + [j for j in range(n) if moves_with(j, -1)]
        self.wheel_links = {j for side in SIDES for j in range(n) if below(j, self.joint[f"{side}_wheel"])}
        self.mass = {j: float(p.getDynamicsInfo(robot, j, **kw)[0]) for j in [-1, *range(n)]}
        self.body_mass = sum(self.mass[j] for j in self.body_links)  # kg
        self.actuated = [self.joint[name] for name in ACTUATORS]
        self.stops = [
            (self.joint[f"{s}_{j}"], infos[self.joint[f"{s}_{j}"]][8:10])
            for s in SIDES
            for j in ("hip", "knee")
        ]
        self.tyres = [self.link[WHEEL_TYRE.format(side=s)] for s in SIDES]
        self.axle_links = [self.joint[f"{s}_wheel"] for s in SIDES]  # the wheel rotors' frames: the axles
        self.axis = {name: np.array(infos[self.joint[name]][13]) for name in ACTUATORS}  # in the child frame

    def link_frame(self, j: int) -> tuple[np.ndarray, np.ndarray]:
        """World position (m) and rotation matrix of link ``j``'s URDF frame (-1: the base's)."""
        p, kw = self.p, {"physicsClientId": self.client}
        if j == -1:
            pos, quat = p.getBasePositionAndOrientation(self.robot, **kw)
        else:
            pos, quat = p.getLinkState(self.robot, j, computeForwardKinematics=True, **kw)[4:6]
        return np.array(pos), np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)

    def body_com(self) -> tuple[np.ndarray, np.ndarray]:
        """World position (m) and velocity (m/s) of the body group's CoM."""
        p, kw = self.p, {"physicsClientId": self.client}
        pos, vel = np.zeros(3), np.zeros(3)
        for j in self.body_links:
            if j == -1:
                c = p.getBasePositionAndOrientation(self.robot, **kw)[0]
                v = p.getBaseVelocity(self.robot, **kw)[0]
            else:
                s = p.getLinkState(
                    self.robot, j, computeLinkVelocity=True, computeForwardKinematics=True, **kw
                )
                c, v = s[0], s[6]
            pos += self.mass[j] * np.array(c)
            vel += self.mass[j] * np.array(v)
        return pos / self.body_mass, vel / self.body_mass

    def joint_signs(self) -> dict[str, float]:
        """Each actuated joint's axis along the world's y (+1 or -1), measured in the current
        posture with the body upright; ValueError if one is not along y."""
        signs = {}
        for name in ACTUATORS:
            _, rot = self.link_frame(self.joint[name])
            axis = rot @ self.axis[name]
            if abs(abs(axis[1]) - 1.0) > AXIS_TOLERANCE:
                raise ValueError(f"{name} turns about {np.round(axis, 4).tolist()} in the world, not about y")
            signs[name] = float(np.sign(axis[1]))
        return signs

    def imu_in_base(self) -> np.ndarray:
        """The IMU frame's rotation in the base frame (a vector's base coordinates = it @ IMU's)."""
        _, base = self.link_frame(-1)
        _, imu = self.link_frame(self.link["imu"])
        return base.T @ imu

    def floor_contacts(self) -> list[tuple[int, float]]:
        """(robot link, normal force N) of each contact point with the floor now."""
        pts = self.p.getContactPoints(bodyA=self.robot, bodyB=self.floor, physicsClientId=self.client)
        return [(int(c[3]), float(c[9])) for c in pts]

    def joint_states(self) -> list[tuple[float, float]]:
        """(position rad, speed rad/s) of each actuated joint, Upkie's convention, ACTUATORS order."""
        states = self.p.getJointStates(self.robot, self.actuated, physicsClientId=self.client)
        return [(float(s[0]), float(s[1])) for s in states]


def measured_joint_signs(model: BulletModel) -> dict[str, float]:
    """The joint signs of Upkie's model in PyBullet, measured at straight legs, upright; the
    model's joint states are left as they were."""
    p, kw = model.p, {"physicsClientId": model.client}
    saved = model.joint_states()
    pos, quat = p.getBasePositionAndOrientation(model.robot, **kw)
    p.resetBasePositionAndOrientation(model.robot, pos, (0.0, 0.0, 0.0, 1.0), **kw)
    for j in model.actuated:
        p.resetJointState(model.robot, j, 0.0, 0.0, **kw)
    signs = model.joint_signs()
    for j, (q, dq) in zip(model.actuated, saved, strict=True):
        p.resetJointState(model.robot, j, q, dq, **kw)
    p.resetBasePositionAndOrientation(model.robot, pos, quat, **kw)
    return signs


class UpkiePlant:
    """Upkie's gym env driven by our controller: a :class:`~wheeljump.plant.Plant`.

    Args:
        spec: the robot the plant stands for (our spec of Upkie: its mass gives the recorded
            weight, its torque limits each servo's ``maximum_torque``); its ``[sim] timestep``
            is the controller's period and must be ``1 / frequency``.
        frequency: the control frequency (Hz; by default ``1 / spec.sim.timestep``), 1000 or
            200 (a whole number of the backend's 1 ms physics steps).
        backend: an upkie backend (by default a headless PyBullet one at the frequency).
        servo_kp: the servos' own position gain (N·m/rad) the kp scales multiply (by default
            the backend's ``torque_control_kp``: 20 on PyBullet).
        servo_kd: the same for the velocity gain (N·m·s/rad; PyBullet's 1).
        max_gain_scale: the env's largest gain scale (< 10).

    Raises:
        InputError: ``upkie`` or ``pybullet`` is missing, the frequency is not one a backend
            runs, or the spec's timestep is not the period.
    """

    def __init__(
        self,
        spec: RobotSpec,
        frequency: float | None = None,
        backend: Any = None,
        servo_kp: float | None = None,
        servo_kd: float | None = None,
        max_gain_scale: float = MAX_GAIN_SCALE,
    ) -> None:
        upkie, pybullet = _import_upkie()
        frequency = 1.0 / spec.sim.timestep if frequency is None else float(frequency)
        substeps = PHYSICS_STEP * frequency
        if frequency <= 0 or abs(1.0 / substeps - round(1.0 / substeps)) > 1e-9 or substeps > 1:
            raise InputError(
                f"the Upkie plant runs at 1000 Hz / a whole number (1000, 200), not {frequency:g} Hz"
            )
        if abs(spec.sim.timestep * frequency - 1.0) > 1e-9:
            raise InputError(
                f"the Upkie plant runs at {frequency:g} Hz but the spec's [sim] timestep is "
                f"{spec.sim.timestep:g} s; set it to {1.0 / frequency:g}"
            )
        self.spec, self.scene = spec, FLAT
        self.timestep = 1.0 / frequency  # s, one control period: one env step
        self.frequency = frequency  # Hz
        if backend is None:
            from upkie.envs.backends.pybullet_backend import PyBulletBackend

            backend = PyBulletBackend(dt=self.timestep, gui=False)
        self.backend = backend
        self.env = upkie.envs.UpkieServos(
            backend=backend, frequency=frequency, regulate_frequency=False, max_gain_scale=max_gain_scale
        )
        self._upkie, self._pybullet = upkie, pybullet
        self.servo_kp = float(
            getattr(backend, "torque_control_kp", math.nan) if servo_kp is None else servo_kp
        )
        self.servo_kd = float(
            getattr(backend, "torque_control_kd", math.nan) if servo_kd is None else servo_kd
        )
        if not (self.servo_kp > 0 and self.servo_kd > 0):
            raise InputError(
                "the Upkie plant needs the servos' gains: pass servo_kp and servo_kd (N·m/rad, N·m·s/rad)"
            )
        self.max_gain_scale = max_gain_scale
        self.signs = [JOINT_SIGNS[name] for name in ACTUATORS]
        act = spec.actuators
        self.maximum_torque = [
            act.torque_speed(name.split("_", 1)[1]).peak_torque for name in ACTUATORS
        ]  # N·m
        self.gravity = spec.gravity  # m/s^2, what the env's accelerometer removed
        self.model: BulletModel | None = None  # PyBullet's robot, for the truth (None on other backends)
        if hasattr(backend, "robot_id") and hasattr(backend, "_bullet"):
            # upkie 13.1.0's PyBullet backend keeps its client id in ``_bullet`` and calls
            # pybullet without it (the default client): one backend per process at a time
            if backend._bullet != 0:
                raise InputError(
                    "the Upkie plant needs PyBullet's default client: close the other plant first"
                )
            floor = self._floor_id(pybullet, backend._bullet, backend.robot_id)
            self.model = BulletModel(pybullet, backend._bullet, backend.robot_id, floor)
            signs = measured_joint_signs(self.model)
            if signs != JOINT_SIGNS:
                raise ValueError(f"Upkie's model has joint signs {signs}, not the plant's {JOINT_SIGNS}")
            imu = self.model.imu_in_base()
            if not np.allclose(imu, IMU_IN_BASE, atol=AXIS_TOLERANCE):
                raise ValueError(
                    f"Upkie's IMU is turned {np.round(imu, 4).tolist()} in the base, not {IMU_IN_BASE}"
                )
            self.tyre_radius, self.tyre_width = tyre_size(self.env.model.urdf_path)  # m
        # Each servo's command bounds, the env's own (Upkie's URDF limits): (position, velocity,
        # feed-forward torque) ranges, in Upkie's convention
        limits = {joint.name: joint.limit for joint in self.env.model.joints}
        self._bounds = [
            (
                (limits[name].lower, limits[name].upper),
                (-limits[name].velocity, limits[name].velocity),
                (-limits[name].effort, limits[name].effort),
            )
            for name in ACTUATORS
        ]
        self.clamped_commands = 0  # control periods at which a command left the env's bounds
        self.non_wheel_contacts = 0  # control periods at which a link but a wheel touched the floor
        self.joint_stop_steps = 0  # control periods at which a hip or knee was at its URDF stop
        self._steps = 0
        self._spine: dict[str, Any] = {}  # the env's last observation (the backend's float64 dict)
        self._action = {name: dict(self.env.get_neutral_action()[name]) for name in ACTUATORS}
        self._state = State()
        self._read_truth: tuple[Any, ...] = ()  # the truth's columns of the last read
        self._demand = [0.0] * len(ACTUATORS)  # N·m, the last host-side demand (slew-limited commands)

    @staticmethod
    def _floor_id(pybullet: Any, client: int, robot: int) -> int:
        """The body id of the floor plane (the one body but the robot)."""
        bodies = [
            pybullet.getBodyUniqueId(i, physicsClientId=client)
            for i in range(pybullet.getNumBodies(physicsClientId=client))
        ]
        others = [b for b in bodies if b != robot]
        if len(others) != 1:
            raise ValueError(f"expected the robot and a floor in PyBullet, found bodies {bodies}")
        return others[0]

    @property
    def time(self) -> float:
        """s, the plant's clock (0 at :meth:`reset`)."""
        return self._steps * self.timestep

    def close(self) -> None:
        """Close the env and its backend (PyBullet's client)."""
        self.env.close()

    def reset(self, length: float, held: RobotSpec | None = None) -> None:
        """The env's reset into the posture ``held``'s controller holds at leg length ``length``
        (m; by default this spec's): body upright, axles at x = 0, tyres' lowest points on the
        floor, at rest.

        The env resets its backend to its ``init_state`` (base pose, joint angles, then one
        physics step); the plant sets that state first. On PyBullet the base height and x
        that put the tyres on the floor come from the URDF's own forward kinematics in the
        posture (the robot's links, not the spec's). Other backends (a real robot) ignore
        the initial state: the robot is where it is.

        PyBullet keeps some solver state across the env's reset: an episode on a plant that
        ran episodes before may differ slightly from one on a fresh plant (measured on
        bench/sim_to_sim.py's diagnostic jumps: a clearance error of -50.70 % instead of
        -50.67 %); for reproducible figures, one fresh plant an episode."""
        from upkie.utils.robot_state import RobotState

        q = self.posture(length, held)
        position = np.array([0.0, 0.0, 0.6])  # m, upkie's default start, for other backends
        if self.model is not None:
            position = self._standing_base(q)
        self.env.init_state = RobotState(joint_configuration=q, position_base_in_world=position)
        _, info = self.env.reset()
        self._spine = info["spine_observation"]
        self._steps = 0
        self.non_wheel_contacts = self.joint_stop_steps = self.clamped_commands = 0
        self._demand = [0.0] * len(ACTUATORS)
        for name, limit in zip(ACTUATORS, self.maximum_torque, strict=True):
            self._action[name].update(
                position=math.nan,
                velocity=0.0,
                feedforward_torque=0.0,
                kp_scale=0.0,
                kd_scale=0.0,
                maximum_torque=limit,
            )
        self.push(0.0)

    def posture(self, length: float, held: RobotSpec | None = None) -> np.ndarray:
        """Upkie's joint angles (rad, its convention, :data:`ACTUATORS` order) of the posture
        ``held``'s controller (by default this spec's) holds at leg length ``length`` (m)."""
        post = kinematics.inverse(self.spec if held is None else held, length)
        ours = [post.q_hip, post.q_knee, 0.0] * 2
        return np.array([s * v for s, v in zip(self.signs, ours, strict=True)])

    def floor_clearance(self, length: float, held: RobotSpec | None = None) -> tuple[float, str]:
        """How far (m) the lowest link but the wheels is above the tyres' lowest point, and
        which link it is, in the posture of :meth:`reset` at leg length ``length`` (m):
        negative, that link reaches below the tyres and the robot stands on it. PyBullet's
        closest points of each link to the floor (its collision shapes, as simulated). Moves
        the robot: :meth:`reset` after it."""
        if self.model is None:
            raise InputError("the Upkie plant measures its floor clearance only on PyBullet")
        m, p, kw = self.model, self._pybullet, {"physicsClientId": self.model.client}
        base = self._standing_base(self.posture(length, held))
        p.resetBasePositionAndOrientation(m.robot, base.tolist(), (0.0, 0.0, 0.0, 1.0), **kw)
        names = {j: name for name, j in m.link.items()}
        gaps = {}
        for j in names:
            pts = p.getClosestPoints(m.robot, m.floor, CLEARANCE_RANGE, linkIndexA=j, **kw)
            if pts:
                gaps[j] = min(float(c[8]) for c in pts)
        tyres = min(gaps[j] for j in m.tyres)
        link = min((j for j in gaps if j not in m.wheel_links), key=gaps.__getitem__)
        return gaps[link] - tyres, names[link]

    def _standing_base(self, q: np.ndarray) -> np.ndarray:
        """Base position (m) that puts both axles at x = 0 and the tyres' lowest points on the
        floor with the body upright and the joints at ``q`` (Upkie's convention)."""
        assert self.model is not None
        m, p, kw = self.model, self._pybullet, {"physicsClientId": self.model.client}
        start = (0.0, 0.0, 1.0)
        p.resetBasePositionAndOrientation(m.robot, start, (0.0, 0.0, 0.0, 1.0), **kw)
        for j, v in zip(m.actuated, q, strict=True):
            p.resetJointState(m.robot, j, float(v), 0.0, **kw)
        axles = [m.link_frame(j)[0] for j in m.axle_links]
        x = float(np.mean([a[0] for a in axles]))
        z = min(a[2] for a in axles)
        return np.array([start[0] - x, 0.0, start[2] - z + self.tyre_radius])

    def read(self) -> State:
        """The controller's view now, from the env's observation alone (the IMU and the servos),
        in our conventions."""
        obs, st, signs = self._spine, self._state, self.signs
        imu = obs["imu"]
        w, x, y, z = imu["orientation"]  # IMU -> attitude reference frame
        base_to_world = ARS_IN_WORLD @ quaternion_matrix(w, x, y, z) @ IMU_IN_BASE.T
        st.t = self.time
        st.pitch, st.yaw = pitch_yaw(base_to_world)
        gyro = IMU_IN_BASE @ np.asarray(imu["angular_velocity"], dtype=float)  # rad/s, base frame
        st.pitch_rate, st.yaw_rate = float(gyro[1]), float(gyro[2])
        accel = IMU_IN_BASE @ np.asarray(imu["linear_acceleration"], dtype=float)  # m/s^2, without gravity
        specific = accel + base_to_world[2] * self.gravity  # + R^T (0, 0, g): the accelerometer's reading
        st.imu_acceleration = (float(specific[0]), float(specific[1]), float(specific[2]))
        servo = obs["servo"]
        pos = [s * servo[name]["position"] for s, name in zip(signs, ACTUATORS, strict=True)]
        vel = [s * servo[name]["velocity"] for s, name in zip(signs, ACTUATORS, strict=True)]
        tau = self._servo_torques()
        st.q_hip, st.q_knee, st.q_wheel = (pos[0], pos[3]), (pos[1], pos[4]), (pos[2], pos[5])
        st.dq_hip, st.dq_knee, st.dq_wheel = (vel[0], vel[3]), (vel[1], vel[4]), (vel[2], vel[5])
        st.hip_torque, st.knee_torque = (tau[0], tau[3]), (tau[1], tau[4])
        if self.model is not None:
            self._read_truth = self._truth_at_read()
        return st

    def _servo_torques(self) -> list[float]:
        """N·m, each servo's torque over the last period (our signs, :data:`ACTUATORS` order):
        zero before the first step after a reset (the backend's reset keeps reporting the
        torques of the previous episode's last step, which no servo applies since)."""
        if self._steps == 0:
            return [0.0] * len(ACTUATORS)
        servo = self._spine["servo"]
        return [s * servo[name]["torque"] for s, name in zip(self.signs, ACTUATORS, strict=True)]

    def drive(self, commands: Sequence[DriveCommand]) -> None:
        """Set each servo's command for the coming period (Upkie's signs): position (NaN where
        ``kp`` is 0: the servo's position loop off), velocity, feed-forward torque (``torque +
        torque_offset``), the gains as scales of the servo's own, and the spec's torque limit.

        Commands beyond the env's bounds (Upkie's URDF joint range, speed and effort limits)
        are clamped to them here, as the env would (without its warning each time), and the
        periods counted in :attr:`clamped_commands` (a hip sent past its stop, say).

        A slew-limited command (finite ``torque_rate_limit``: the servo has no slew limit) is
        computed here instead, as the MuJoCo plant's drives do: its PD torque on the last
        read's encoders, slewed from the last period's demand, sent as a pure feed-forward.

        Raises:
            InputError: a gain is beyond what the servo expresses (``max_gain_scale`` times
                its own gain).
        """
        st = self._state
        q = (st.q_hip[0], st.q_knee[0], st.q_wheel[0], st.q_hip[1], st.q_knee[1], st.q_wheel[1])
        dq = (st.dq_hip[0], st.dq_knee[0], st.dq_wheel[0], st.dq_hip[1], st.dq_knee[1], st.dq_wheel[1])
        clamped = False
        for i, (name, cmd) in enumerate(zip(ACTUATORS, commands, strict=True)):
            position, velocity, torque, kp, kd, rate, offset = cmd
            action, s = self._action[name], self.signs[i]
            demand = torque + kp * (position - q[i]) + kd * (velocity - dq[i]) + offset  # N·m, ours
            if rate != math.inf:
                prev, step = self._demand[i], rate * self.timestep
                demand = min(max(demand, prev - step), prev + step)
                torque, kp, kd, offset = demand, 0.0, 0.0, 0.0
            self._demand[i] = demand
            kp_scale, kd_scale = kp / self.servo_kp, kd / self.servo_kd
            for gain, value, scale in (("kp", kp, kp_scale), ("kd", kd, kd_scale)):
                if scale > self.max_gain_scale:
                    servo = self.servo_kp if gain == "kp" else self.servo_kd
                    raise InputError(
                        f"{name}: {gain} {value:.4g} is beyond the servo's {self.max_gain_scale:g} x "
                        f"{servo:g} = {self.max_gain_scale * servo:.4g}"
                    )
            values = (s * position if kp else math.nan, s * velocity, s * (torque + offset))
            bounded = [
                min(max(v, lo), hi) if v == v else v
                for v, (lo, hi) in zip(values, self._bounds[i], strict=True)
            ]
            clamped = clamped or any(
                b != v for b, v in zip(bounded, values, strict=True) if v == v
            )  # NaN: no position
            action["position"], action["velocity"], action["feedforward_torque"] = bounded
            action["kp_scale"], action["kd_scale"] = kp_scale, kd_scale
        if clamped:
            self.clamped_commands += 1

    def push(self, force: float) -> None:
        """Push the body along +x with ``force`` (N) from now until changed, at the torso's
        CoM, through the backend's external forces (applied at every physics substep).

        Raises:
            InputError: a push (not 0) on a backend that takes no external force (a real robot).
        """
        set_forces = getattr(self.backend, "set_external_forces", None)
        if set_forces is None:
            if force:
                raise InputError("the Upkie plant pushes the body only on a simulated backend (PyBullet)")
            return
        from upkie.utils.external_force import ExternalForce

        set_forces({PUSH_LINK: ExternalForce([float(force), 0.0, 0.0])})

    def step(self) -> None:
        """One env step (one control period), then the counters of floor contacts and stops."""
        _, _, _, _, info = self.env.step(self._action)
        self._spine = info["spine_observation"]
        self._steps += 1
        if self.model is None:
            return
        if any(link not in self.model.wheel_links for link, _ in self.model.floor_contacts()):
            self.non_wheel_contacts += 1
        states = self._pybullet.getJointStates(
            self.model.robot, [j for j, _ in self.model.stops], physicsClientId=self.model.client
        )
        if any(
            min(s[0] - lo, hi - s[0]) < JOINT_STOP_MARGIN
            for s, (_, (lo, hi)) in zip(states, self.model.stops, strict=True)
        ):
            self.joint_stop_steps += 1

    def fault(self) -> str | None:
        """None unless PyBullet's state is no longer finite (other backends: None)."""
        if self.model is None:
            return None
        m, p, kw = self.model, self._pybullet, {"physicsClientId": self.model.client}
        pos, quat = p.getBasePositionAndOrientation(m.robot, **kw)
        lin, ang = p.getBaseVelocity(m.robot, **kw)
        joints = [v for s in m.joint_states() for v in s]
        if not math.isfinite(sum(pos) + sum(quat) + sum(lin) + sum(ang) + sum(joints)):
            return "non-finite state"
        return None

    def _truth_at_read(self) -> tuple[Any, ...]:
        """The truth's columns taken at the read that starts a period: pitch, hip and knee
        angles, knee speeds, ground forces (N), body vz (m/s); our conventions."""
        assert self.model is not None
        m = self.model
        _, rot = m.link_frame(-1)
        pitch, _ = pitch_yaw(rot)
        js, s = m.joint_states(), self.signs
        hip = (s[0] * js[0][0], s[3] * js[3][0])
        knee = (s[1] * js[1][0], s[4] * js[4][0])
        knee_speed = (s[1] * js[1][1], s[4] * js[4][1])
        force = [0.0, 0.0]
        for link, fn in m.floor_contacts():
            if link in m.tyres:
                force[m.tyres.index(link)] += fn
        _, vel = m.body_com()
        return pitch, hip, knee, knee_speed, (force[0], force[1]), float(vel[2])

    def wheel_bottoms(self) -> tuple[float, float]:
        """Height (m) of each tyre's lowest point now: the cylinder's rim or edge, whichever is lower."""
        assert self.model is not None
        out = []
        for side, j in zip(SIDES, self.model.axle_links, strict=True):
            pos, rot = self.model.link_frame(j)
            az = float((rot @ self.model.axis[f"{side}_wheel"])[2])  # z of the wheel axis
            out.append(
                float(pos[2])
                - self.tyre_radius * math.sqrt(max(0.0, 1.0 - az * az))
                - self.tyre_width / 2 * abs(az)
            )
        return out[0], out[1]

    def truth(self) -> Truth:
        """The ground truth of the period just stepped, from PyBullet (see
        :class:`~wheeljump.plant.Truth`): the torques are the servos' last substep's (what
        PyBullet applied), ``knee_torque_cmd`` the same (the servo's demand within its limit).

        Raises:
            InputError: the backend is not PyBullet (no truth to read).
        """
        if self.model is None:
            raise InputError("the Upkie plant has ground truth only on PyBullet")
        pitch, hip, knee, knee_speed, force, vz = self._read_truth
        com, _ = self.model.body_com()
        axle_x = tuple(float(self.model.link_frame(j)[0][0]) for j in self.model.axle_links)
        tau = self._servo_torques()
        knee_tau = (tau[1], tau[4])
        return new_truth(
            (
                self.time,
                float(com[2]),  # body_height
                vz,  # body_vz
                float(com[0]),  # body_x
                pitch,
                self.wheel_bottoms(),
                axle_x,
                hip,
                knee,
                knee_speed,
                knee_tau,  # knee_torque_cmd
                knee_tau,  # knee_torque
                (tau[0], tau[3]),  # hip_torque
                (tau[2], tau[5]),  # wheel_torque
                force,  # ground_force
                0.0,  # scene_force: a flat floor
            )
        )


__all__ = ["JOINT_SIGNS", "MISSING_EXTRA", "UpkiePlant", "measured_joint_signs"]
