"""RobotSpec -> MJCF -> mujoco.MjModel.

Full 3D, floating base, six torque-driven joints (per side: hip, knee, wheel),
cylinder wheels on a floor plane. Point masses are small spheres that carry
mass but never collide; only the wheels and the body box touch the floor.
Each actuator's ``ctrlrange`` is its group's peak torque (clamped by MuJoCo; the torque
limit when no peak is given); the rest of the torque-speed curve is the drives'
(:mod:`drive`, run by :mod:`sim`).
"""

from __future__ import annotations

import math
from functools import lru_cache

import mujoco

from wheeljump.errors import InputError
from wheeljump.robot import KNEE_RANGE as KNEE_RANGE  # re-exported: the old home of the name
from wheeljump.robot import POINT_RADIUS, Leg, RobotSpec
from wheeljump.scene import FLAT, Obstacle, Scene

TERRAIN_PREFIX = "terrain_"  # the scene's geoms: terrain_0, terrain_1, ... nearest first
TERRAIN_WIDTH = 4.0  # m across the robot's path

SIDES = ("left", "right")  # left is +y
JOINTS = ("hip", "knee", "wheel")

# Floor contact, a tyre-like compliance: time constant 15 ms, overdamped (1.5), and an
# impedance that starts soft (0.5 at contact, 0.99 beyond 3 mm of penetration); rest
# penetration 1.6 mm, about 15 mm at a 0.4 m landing.
# Measured: with a hard-onset contact (solimp 0.9 0.95 0.001) the wheels bounce on and off
# the ground for a few ms as the push-off load fades, and the clearance jumps by up to 7 %
# between take-off speeds 0.002 m/s apart (a chaotic objective no optimizer can polish);
# with this one the clearance is smooth in the plan (largest step 0.2-0.7 % over the same
# sweeps at 0.3 m). Stiffer contacts (4-10 ms) chatter under a 35 N·m push.
CONTACT_SOLREF = "0.015 1.5"
CONTACT_SOLIMP = "0.5 0.99 0.003"


def _f(x: float) -> str:
    return f"{x:.9g}"


RIGID_CONTACT = ("0.005 1", "0.9 0.95 0.001")  # (solref, solimp) near a rigid point contact


def _mass_geom(name: str, mass: float, inertia: float | None, z: float) -> str:
    """A non-colliding geom of ``mass`` (kg) at ``(0, 0, z)`` whose pitch inertia about its
    centre is ``inertia`` (kg m^2): a point sphere when None, else a box along z (or a
    sphere, when the inertia is below the thinnest box's) sized to carry it."""
    pos = "" if z == 0 else f' pos="0 0 {_f(z)}"'
    r = POINT_RADIUS
    if inertia is None or mass <= 0:
        shape = f'type="sphere" size="{r}"'
    elif 3 * inertia / mass > 2 * r * r:  # box half-sizes r, r, h: Iyy = m (r^2 + h^2) / 3
        shape = f'type="box" size="{r} {r} {_f(math.sqrt(3 * inertia / mass - r * r))}"'
    else:  # a sphere: I = 2/5 m radius^2
        shape = f'type="sphere" size="{_f(math.sqrt(2.5 * inertia / mass))}"'
    return f'<geom name="{name}" {shape}{pos} mass="{_f(mass)}" class="point"/>'


def _joint_extra(armature: float, rng: tuple[float, float] | None = None) -> str:
    """Attributes of the richer contract on a joint (empty when they are left out)."""
    out = ""
    if rng is not None:
        out += f' range="{_f(rng[0])} {_f(rng[1])}"'
    if armature > 0:
        out += f' armature="{_f(armature)}"'
    return out


def _calf_geom(side: str, lg: Leg) -> str:
    z = -(lg.calf_length if lg.calf_com is None else lg.calf_com)
    return "\n          " + _mass_geom(f"{side}_calf_mass", lg.calf_mass, lg.calf_inertia, z)


def _wheel_mass_geom(side: str, spec: RobotSpec) -> str:
    """The wheel's mass and spin inertia on a non-colliding cylinder (I = m r^2 / 2)."""
    wh = spec.wheel
    assert wh.inertia is not None
    r = math.sqrt(2 * wh.inertia / wh.mass)
    return (
        f'\n            <geom name="{side}_wheel_mass" type="cylinder" size="{_f(r)} {_f(wh.width / 2)}" '
        f'zaxis="0 1 0" mass="{_f(wh.mass)}" class="point"/>'
    )


def _terrain(scene: Scene, spec: RobotSpec, solref: str, solimp: str) -> str:
    """The scene's steps and obstacles as boxes on the floor (its contact and friction)."""
    out = []
    for i, f in enumerate(scene.features):
        half = (f.end - f.start) / 2
        rgba = "0.75 0.45 0.25 1" if isinstance(f, Obstacle) else "0.55 0.6 0.5 1"
        out.append(
            f'\n    <geom name="{TERRAIN_PREFIX}{i}" type="box" pos="{_f(f.start + half)} 0 {_f(f.height / 2)}" '
            f'size="{_f(half)} {_f(TERRAIN_WIDTH / 2)} {_f(f.height / 2)}" rgba="{rgba}" contype="0" '
            f'conaffinity="1" condim="3" friction="{_f(spec.ground.friction)} 0.005 0.0001" '
            f'solref="{solref}" solimp="{solimp}"/>'
        )
    return "".join(out)


def mjcf(
    spec: RobotSpec,
    leg_stiffness: tuple[float, float, float] | None = None,
    contact: tuple[str, str] = (CONTACT_SOLREF, CONTACT_SOLIMP),
    scene: Scene = FLAT,
) -> str:
    """The MJCF text of the robot.

    Args:
        spec: the robot.
        leg_stiffness: optional ``(stiffness N·m/rad, q_hip rad, q_knee rad)``: adds a
            joint spring on hips and knees around that posture. Used only to hold
            the legs rigid for linearisation checks; jumps and stance never use it.
        contact: the floor contact's MuJoCo ``(solref, solimp)``; :data:`RIGID_CONTACT`
            for checks against models that assume a rigid contact.
        scene: steps and obstacles on the floor (:mod:`scene`), geoms ``terrain_<i>``.
    """
    solref, solimp = contact
    b, lg, wh, act = spec.body, spec.leg, spec.wheel, spec.actuators
    sx, sy, sz = (s / 2 for s in b.size)
    imu = (0.0, 0.0) if b.imu_position is None else b.imu_position  # m, from the body's CoM
    z0 = lg.thigh_length + lg.calf_length + wh.radius + sz  # base height with straight legs
    fr = act.joint_friction
    # The richer contract (each left out: the lumped model as before, same MJCF text).
    mirror = -1.0 if lg.knee_direction == "backward" else 1.0  # backward knees: the mirror image
    com_x, com_z = (0.0, sz) if b.com_offset is None else (mirror * b.com_offset[0], b.com_offset[1])
    z0 += com_z - sz
    hip_pos_x = "0" if b.com_offset is None else _f(-com_x)
    hip_range = None
    if lg.hip_range is not None:
        hip_range = lg.hip_range if mirror > 0 else (-lg.hip_range[1], -lg.hip_range[0])
    knee_range = lg.knee_stops
    hip_extra = _joint_extra(act.hip_armature, hip_range)
    knee_extra = _joint_extra(act.knee_armature)
    wheel_extra = _joint_extra(act.wheel_armature)
    rich_thigh = lg.thigh_com is not None or lg.thigh_inertia is not None
    rich_calf = lg.calf_com is not None or lg.calf_inertia is not None
    spring_hip = spring_knee = ""
    if leg_stiffness is not None:
        k, qh, qk = leg_stiffness
        spring_hip = f' stiffness="{_f(k)}" springref="{_f(qh)}"'
        spring_knee = f' stiffness="{_f(k)}" springref="{_f(qk)}"'
    legs = []
    for side in SIDES:
        y = lg.hip_spacing / 2 * (1 if side == "left" else -1)
        legs.append(f"""
      <body name="{side}_thigh" pos="{hip_pos_x} {_f(y)} {_f(-com_z)}">
        <joint name="{side}_hip" damping="{_f(act.hip_damping)}" frictionloss="{_f(fr)}"{spring_hip}{hip_extra}/>
        {_mass_geom(f"{side}_hip_mass", lg.thigh_mass, lg.thigh_inertia, -(lg.thigh_com or 0.0)) if rich_thigh else f'<geom name="{side}_hip_mass" type="sphere" size="{POINT_RADIUS}" mass="{_f(lg.thigh_mass)}" class="point"/>'}
        <geom name="{side}_knee_motor" type="sphere" size="{POINT_RADIUS}" pos="0 0 {_f(-lg.thigh_length)}" mass="{_f(lg.knee_motor_mass)}" class="point"/>
        <geom name="{side}_thigh_link" type="capsule" fromto="0 0 0 0 0 {_f(-lg.thigh_length)}" size="0.008" mass="0" class="visual"/>
        <body name="{side}_calf" pos="0 0 {_f(-lg.thigh_length)}">
          <joint name="{side}_knee" range="{_f(knee_range[0])} {_f(knee_range[1])}" damping="{_f(act.knee_damping)}" frictionloss="{_f(fr)}"{spring_knee}{knee_extra}/>
          <geom name="{side}_calf_link" type="capsule" fromto="0 0 0 0 0 {_f(-lg.calf_length)}" size="0.008" mass="0" class="visual"/>
          <geom name="{side}_axle_mass" type="sphere" size="{POINT_RADIUS}" pos="0 0 {_f(-lg.calf_length)}" mass="{_f(wh.axle_mass if rich_calf else lg.calf_mass + wh.axle_mass)}" class="point"/>{_calf_geom(side, lg) if rich_calf else ""}
          <body name="{side}_wheel" pos="0 0 {_f(-lg.calf_length)}">
            <joint name="{side}_wheel" damping="{_f(act.wheel_damping)}"{wheel_extra}/>
            <geom name="{side}_wheel" type="cylinder" size="{_f(wh.radius)} {_f(wh.width / 2)}" zaxis="0 1 0" mass="{_f(wh.mass if wh.inertia is None else 0.0)}" class="collide" rgba="0.15 0.15 0.15 1"/>{_wheel_mass_geom(side, spec) if wh.inertia is not None else ""}
            <site name="{side}_wheel_touch" type="cylinder" size="{_f(wh.radius * 1.02)} {_f(wh.width / 2 * 1.1)}" zaxis="0 1 0" rgba="0 0 0 0"/>
          </body>
        </body>
      </body>""")
    actuators = []
    for side in SIDES:
        for j in JOINTS:
            lim = act.torque_speed(j).peak_torque
            actuators.append(
                f'    <motor name="{side}_{j}" joint="{side}_{j}" ctrlrange="{_f(-lim)} {_f(lim)}"/>'
            )
    sensors = [
        '    <framequat name="base_quat" objtype="body" objname="base"/>',
        '    <gyro name="base_gyro" site="imu"/>',
        '    <accelerometer name="base_accel" site="imu"/>',
        '    <framepos name="base_pos" objtype="body" objname="base"/>',
        '    <framelinvel name="base_linvel" objtype="body" objname="base"/>',
    ]
    for side in SIDES:
        for j in JOINTS:
            sensors.append(f'    <jointpos name="{side}_{j}_pos" joint="{side}_{j}"/>')
            sensors.append(f'    <jointvel name="{side}_{j}_vel" joint="{side}_{j}"/>')
            sensors.append(f'    <actuatorfrc name="{side}_{j}_torque" actuator="{side}_{j}"/>')
        sensors.append(f'    <touch name="{side}_wheel_force" site="{side}_wheel_touch"/>')
        sensors.append(f'    <framepos name="{side}_axle_pos" objtype="body" objname="{side}_wheel"/>')
    nl = "\n"
    return f"""<mujoco model="wheeljump_{spec.hash()}">
  <compiler angle="radian" autolimits="true" inertiafromgeom="true"/>
  <option timestep="{_f(spec.sim.timestep)}" gravity="0 0 {_f(-spec.gravity)}" integrator="implicitfast"/>
  <visual><global offwidth="1280" offheight="720"/></visual>
  <default>
    <joint type="hinge" axis="0 1 0"/>
    <default class="point"><geom contype="0" conaffinity="0" group="3" rgba="0.8 0.3 0.2 1"/></default>
    <default class="visual"><geom contype="0" conaffinity="0" group="1" rgba="0.6 0.6 0.65 1"/></default>
    <default class="collide"><geom contype="1" conaffinity="0" condim="3" friction="{_f(spec.ground.friction)} 0.005 0.0001" solref="{solref}" solimp="{solimp}"/></default>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.85 0.85 0.85" rgb2="0.7 0.7 0.7" width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>
  </asset>
  <worldbody>
    <light pos="0 -1 3" dir="0 0.3 -1" directional="true"/>
    <geom name="floor" type="plane" size="20 20 0.1" material="grid" contype="0" conaffinity="1" condim="3" friction="{_f(spec.ground.friction)} 0.005 0.0001" solref="{solref}" solimp="{solimp}"/>{_terrain(scene, spec, solref, solimp)}
    <body name="base" pos="0 0 {_f(z0)}">
      <freejoint name="root"/>
      <geom name="body" type="box" size="{_f(sx)} {_f(sy)} {_f(sz)}" mass="{_f(b.mass)}" class="collide" rgba="0.2 0.45 0.8 1"/>
      <site name="imu" pos="{_f(imu[0])} 0 {_f(imu[1])}" size="0.01"/>
      <camera name="side" pos="0 -1.6 0.35" xyaxes="1 0 0 0 0 1" mode="trackcom"/>{"".join(legs)}
    </body>
  </worldbody>
  <actuator>
{nl.join(actuators)}
  </actuator>
  <sensor>
{nl.join(sensors)}
  </sensor>
</mujoco>
"""


@lru_cache(maxsize=32)
def build(
    spec: RobotSpec,
    leg_stiffness: tuple[float, float, float] | None = None,
    contact: tuple[str, str] = (CONTACT_SOLREF, CONTACT_SOLIMP),
    scene: Scene = FLAT,
) -> mujoco.MjModel:
    """Compiled model (cached per spec; MjModel is read-only in use).

    Raises:
        InputError: MuJoCo refuses the model the spec describes (its reason, in one line).
    """
    try:
        return mujoco.MjModel.from_xml_string(mjcf(spec, leg_stiffness, contact, scene))
    except ValueError as e:
        reason = " ".join(str(e).replace("Error:", "").split())
        raise InputError(f"the robot spec cannot be simulated; MuJoCo: {reason}") from None
