"""Upkie's own model and conventions as the Upkie plant reads them (:mod:`wheeljump.upkie_plant`).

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

PyBullet's own state of the robot (:class:`BulletModel` and the functions after it) gives the
ground truth, on the PyBullet backend only.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np

from wheeljump import kinematics
from wheeljump.commands import ACTUATORS
from wheeljump.errors import InputError
from wheeljump.plant import Truth, new_truth
from wheeljump.robot import RobotSpec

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


def posture(spec: RobotSpec, length: float) -> np.ndarray:
    """Upkie's joint angles (rad, its convention, :data:`ACTUATORS` order) of the posture
    ``spec``'s controller holds at leg length ``length`` (m)."""
    post = kinematics.inverse(spec, length)
    ours = [post.q_hip, post.q_knee, 0.0] * 2
    return np.array([JOINT_SIGNS[name] * v for name, v in zip(ACTUATORS, ours, strict=True)])


def push_body(backend: Any, force: float) -> None:
    """Push the body along +x with ``force`` (N) from now until changed, at the torso's CoM,
    through the backend's external forces (applied at every physics substep).

    Raises:
        InputError: a push (not 0) on a backend that takes no external force (a real robot).
    """
    set_forces = getattr(backend, "set_external_forces", None)
    if set_forces is None:
        if force:
            raise InputError("the Upkie plant pushes the body only on a simulated backend (PyBullet)")
        return
    from upkie.utils.external_force import ExternalForce

    set_forces({PUSH_LINK: ExternalForce([float(force), 0.0, 0.0])})


def floor_id(pybullet: Any, client: int, robot: int) -> int:
    """The body id of the floor plane (the one body but the robot)."""
    bodies = [
        pybullet.getBodyUniqueId(i, physicsClientId=client)
        for i in range(pybullet.getNumBodies(physicsClientId=client))
    ]
    others = [b for b in bodies if b != robot]
    if len(others) != 1:
        raise ValueError(f"expected the robot and a floor in PyBullet, found bodies {bodies}")
    return others[0]


def standing_base(model: BulletModel, q: np.ndarray, tyre_radius: float) -> np.ndarray:
    """Base position (m) that puts both axles at x = 0 and the tyres' lowest points on the
    floor with the body upright and the joints at ``q`` (Upkie's convention); leaves the
    robot in that posture."""
    p, kw = model.p, {"physicsClientId": model.client}
    start = (0.0, 0.0, 1.0)
    p.resetBasePositionAndOrientation(model.robot, start, (0.0, 0.0, 0.0, 1.0), **kw)
    for j, v in zip(model.actuated, q, strict=True):
        p.resetJointState(model.robot, j, float(v), 0.0, **kw)
    axles = [model.link_frame(j)[0] for j in model.axle_links]
    x = float(np.mean([a[0] for a in axles]))
    z = min(a[2] for a in axles)
    return np.array([start[0] - x, 0.0, start[2] - z + tyre_radius])


def floor_gap(model: BulletModel, base: np.ndarray) -> tuple[float, str]:
    """How far (m) the lowest link but the wheels is above the tyres' lowest point, and which
    link, with the base at ``base`` (upright): PyBullet's closest points of each link to the
    floor (its collision shapes, as simulated)."""
    p, kw = model.p, {"physicsClientId": model.client}
    p.resetBasePositionAndOrientation(model.robot, base.tolist(), (0.0, 0.0, 0.0, 1.0), **kw)
    names = {j: name for name, j in model.link.items()}
    gaps = {}
    for j in names:
        pts = p.getClosestPoints(model.robot, model.floor, CLEARANCE_RANGE, linkIndexA=j, **kw)
        if pts:
            gaps[j] = min(float(c[8]) for c in pts)
    tyres = min(gaps[j] for j in model.tyres)
    link = min((j for j in gaps if j not in model.wheel_links), key=gaps.__getitem__)
    return gaps[link] - tyres, names[link]


def truth_at_read(model: BulletModel, signs: list[float]) -> tuple[Any, ...]:
    """The truth's columns taken at the read that starts a period: pitch, hip and knee angles,
    knee speeds, ground forces (N), body vz (m/s); our conventions (``signs``: Upkie's joint of
    each of ours, :data:`ACTUATORS` order)."""
    _, rot = model.link_frame(-1)
    pitch, _ = pitch_yaw(rot)
    js, s = model.joint_states(), signs
    hip = (s[0] * js[0][0], s[3] * js[3][0])
    knee = (s[1] * js[1][0], s[4] * js[4][0])
    knee_speed = (s[1] * js[1][1], s[4] * js[4][1])
    force = [0.0, 0.0]
    for link, fn in model.floor_contacts():
        if link in model.tyres:
            force[model.tyres.index(link)] += fn
    _, vel = model.body_com()
    return pitch, hip, knee, knee_speed, (force[0], force[1]), float(vel[2])


def truth(
    model: BulletModel,
    time: float,
    at_read: tuple[Any, ...],
    torques: list[float],
    tyre_radius: float,
    tyre_width: float,
) -> Truth:
    """The ground truth of the period just stepped (:class:`~wheeljump.plant.Truth`):
    ``at_read`` the columns of its read (:func:`truth_at_read`), ``torques`` (N·m, ours,
    :data:`ACTUATORS` order) the servos' last substep's, what PyBullet applied
    (``knee_torque_cmd`` the same: the servo's demand within its limit)."""
    pitch, hip, knee, knee_speed, force, vz = at_read
    com, _ = model.body_com()
    axle_x = tuple(float(model.link_frame(j)[0][0]) for j in model.axle_links)
    knee_tau = (torques[1], torques[4])
    bottoms = wheel_bottoms(model, tyre_radius, tyre_width)
    return new_truth(
        (time, float(com[2]), vz, float(com[0]), pitch, bottoms, axle_x, hip, knee, knee_speed)
        + (
            knee_tau,
            knee_tau,
            (torques[0], torques[3]),
            (torques[2], torques[5]),
            force,
            0.0,
        )  # no scene force
    )


def wheel_bottoms(model: BulletModel, tyre_radius: float, tyre_width: float) -> tuple[float, float]:
    """Height (m) of each tyre's lowest point now: the cylinder's rim or edge, whichever is lower."""
    out = []
    for side, j in zip(SIDES, model.axle_links, strict=True):
        pos, rot = model.link_frame(j)
        az = float((rot @ model.axis[f"{side}_wheel"])[2])  # z of the wheel axis
        out.append(
            float(pos[2]) - tyre_radius * math.sqrt(max(0.0, 1.0 - az * az)) - tyre_width / 2 * abs(az)
        )
    return out[0], out[1]


def off_wheels_on_floor(model: BulletModel) -> bool:
    """A link other than a wheel's touches the floor now."""
    return any(link not in model.wheel_links for link, _ in model.floor_contacts())


def at_a_stop(model: BulletModel) -> bool:
    """A hip or knee is within :data:`JOINT_STOP_MARGIN` of its URDF limit now."""
    states = model.p.getJointStates(model.robot, [j for j, _ in model.stops], physicsClientId=model.client)
    return any(
        min(s[0] - lo, hi - s[0]) < JOINT_STOP_MARGIN
        for s, (_, (lo, hi)) in zip(states, model.stops, strict=True)
    )


def state_finite(model: BulletModel) -> bool:
    """PyBullet's state of the robot (base pose and velocity, joints) is finite."""
    p, kw = model.p, {"physicsClientId": model.client}
    pos, quat = p.getBasePositionAndOrientation(model.robot, **kw)
    lin, ang = p.getBaseVelocity(model.robot, **kw)
    joints = [v for s in model.joint_states() for v in s]
    return math.isfinite(sum(pos) + sum(quat) + sum(lin) + sum(ang) + sum(joints))


def imu_reading(
    imu: dict[str, Any], gravity: float
) -> tuple[float, float, float, float, tuple[float, float, float]]:
    """(pitch, yaw, pitch rate, yaw rate, specific force in the base frame) of the env's IMU
    observation, in our conventions: the env's acceleration is without gravity, so ``gravity``
    (m/s^2) is added back along the measured orientation."""
    w, x, y, z = imu["orientation"]  # IMU -> attitude reference frame
    base_to_world = ARS_IN_WORLD @ quaternion_matrix(w, x, y, z) @ IMU_IN_BASE.T
    pitch, yaw = pitch_yaw(base_to_world)
    gyro = IMU_IN_BASE @ np.asarray(imu["angular_velocity"], dtype=float)  # rad/s, base frame
    accel = IMU_IN_BASE @ np.asarray(imu["linear_acceleration"], dtype=float)  # m/s^2, without gravity
    specific = accel + base_to_world[2] * gravity  # + R^T (0, 0, g): the accelerometer's reading
    return (
        pitch,
        yaw,
        float(gyro[1]),
        float(gyro[2]),
        (float(specific[0]), float(specific[1]), float(specific[2])),
    )


__all__ = [
    "JOINT_SIGNS",
    "MISSING_EXTRA",
    "BulletModel",
    "at_a_stop",
    "floor_gap",
    "floor_id",
    "imu_reading",
    "measured_joint_signs",
    "off_wheels_on_floor",
    "pitch_yaw",
    "posture",
    "push_body",
    "quaternion_matrix",
    "standing_base",
    "state_finite",
    "truth",
    "truth_at_read",
    "tyre_size",
    "wheel_bottoms",
]
