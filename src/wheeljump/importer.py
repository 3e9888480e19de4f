"""URDF / MJCF -> RobotSpec: read a wheeled biped's model and lump it into the contract.

MuJoCo's compiler reads the file (URDF or MJCF); meshes are optional: when their files
are missing the mesh geoms are dropped (inertials, joints and limits are what count).

Each leg is found from its wheel joint (a hinge named ``*wheel*``, or given with
``--map wheel_left=...``): its knee is the nearest hinge above the wheel whose axis is
parallel to the wheel's, its hip the next one; any other joint on the way to the base
(a hip roll, say) is locked at zero and its links go to the body. ``mapping`` overrides
any of the six (``hip_left``, ``knee_left``, ``wheel_left``, ``*_right``).

Lumping (per leg, in the zero configuration, the sagittal plane x-z):

- body: every link that moves with the base (locked joints included);
- wheel: every link that turns with the wheel joint;
- thigh links (between hip and knee joints): a link whose CoM lies a fraction ``s``
  along hip->knee is split ``(1 - s)`` to ``thigh_mass`` (at the hip) and ``s`` to
  ``knee_motor_mass`` (at the knee): mass and CoM kept;
- calf links (between knee and wheel joints): split the same way between
  ``knee_motor_mass`` and ``calf_mass`` (at the axle); a link whose CoM lies at the
  axle (``s >= AXLE_FRACTION``; a wheel motor's stator) goes whole to ``axle_mass``.

The body box: its height is twice the body group's CoM height above the hip axis (the
contract's hips sit at the box's bottom face), its length and width then match the
group's pitch and roll inertia about its CoM. ``hip_spacing`` is the wheel track (the
model puts the wheels at +-hip_spacing/2). The wheel is the largest cylinder turning
with the wheel joint. ``min_length`` is the shortest hip-to-axle distance the knee and
hip stops allow with the hip->axle line vertical.

Torque limits are the joints' effort limits (URDF ``effort``, MJCF
``actuatorfrcrange``, else the actuators' force range); the speed limit is the smallest
hip/knee URDF ``velocity`` (MuJoCo's compiler drops it, so it is read from the URDF's
``<limit>`` elements). Damping and dry friction are the joints'.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from wheeljump import robot as robot_mod
from wheeljump.errors import InputError
from wheeljump.robot import KNEE_RANGE, RobotSpec

SIDES = ("left", "right")
ROLES = ("hip", "knee", "wheel")
MAP_KEYS = tuple(f"{role}_{side}" for side in SIDES for role in ROLES)
AXLE_FRACTION = 0.85  # a calf link whose CoM lies this far along knee->axle is at the axle
PARALLEL = 0.95  # |cos| between two joint axes for them to count as parallel (pitch joints)


@dataclass(frozen=True)
class LegImport:
    """What was measured on one leg of the source (SI units)."""

    joints: dict[str, str]  # role -> joint name
    thigh_length: float  # m
    calf_length: float  # m
    thigh_mass: float  # kg, at the hip
    knee_motor_mass: float  # kg
    calf_mass: float  # kg
    axle_mass: float  # kg
    wheel_mass: float  # kg
    wheel_radius: float  # m
    wheel_width: float  # m
    wheel_spin_inertia: float  # kg m^2, the wheel group about the wheel axis
    wheel_y: float  # m, lateral position of the wheel centre
    inertia_about_hip: float  # kg m^2, the thigh+calf links (no wheel) about the hip axis, straight leg
    lumped_inertia_about_hip: float  # kg m^2, the same for the lumped point masses
    hip_zero: float = 0.0  # rad, the thigh's angle from straight down in the source's zero pose
    knee_zero: float = 0.0  # rad, the knee's bend in the source's zero pose
    # With links kept (``links=True``): (mass kg, CoM m along the link, pitch inertia about
    # the CoM kg m^2) of the thigh and calf links, and the parts at the knee and axle (kg).
    thigh_link: tuple[float, float, float] = (0.0, 0.0, 0.0)
    calf_link: tuple[float, float, float] = (0.0, 0.0, 0.0)
    knee_parts: float = 0.0
    axle_parts: float = 0.0


@dataclass(frozen=True)
class Imported:
    """The lumped spec and the account of what was lumped, locked and dropped."""

    spec: RobotSpec
    legs: dict[str, LegImport]
    source_mass: float  # kg, every link of the robot
    source_com_height: float  # m, the whole robot's CoM above the axles, straight legs
    body_com_x: float  # m, the body group's CoM ahead of the hip axis (not in the contract)
    notes: list[str] = field(default_factory=list)


# --- reading -------------------------------------------------------------------------


def _load(path: Path) -> tuple[mujoco.MjModel, list[str]]:
    """Compile the file; drop mesh geoms (and meshes) when their files cannot be read."""
    notes: list[str] = []
    if not path.is_file():
        raise InputError(f"model file {path} not found (give a .urdf or MuJoCo .xml file)")
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except Exception as e:  # MuJoCo raises ValueError with a multi-line message
        reason = " ".join(str(e).replace("Error:", "").split())
        raise InputError(f"model file {path} cannot be read as URDF or MJCF: {reason}") from None
    spec.compiler.fusestatic = False  # keep every link: the base must not fuse into the world
    if path.suffix.lower() == ".urdf" and spec.compiler.discardvisual:
        notes.append("dropped the URDF's <visual> geoms (MuJoCo's compiler reads <collision> and <inertial>)")
    try:
        return spec.compile(), notes
    except Exception:
        pass
    meshes = [g for g in spec.geoms if g.type == mujoco.mjtGeom.mjGEOM_MESH]
    for g in meshes:
        spec.delete(g)
    for me in list(spec.meshes):
        spec.delete(me)
    if meshes:
        notes.append(
            f"dropped {len(meshes)} mesh geoms (mesh files not readable); inertias come from the "
            "links' <inertial> elements and the remaining geoms"
        )
    try:
        return spec.compile(), notes
    except Exception as e:
        reason = " ".join(str(e).replace("Error:", "").split())
        raise InputError(f"model file {path} cannot be compiled by MuJoCo: {reason}") from None


def _urdf_velocity_limits(path: Path) -> dict[str, float]:
    """URDF joint name -> ``<limit velocity>`` (rad/s); empty for MJCF."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError:
        return {}
    if root.tag != "robot":
        return {}
    out: dict[str, float] = {}
    for j in root.iter("joint"):
        lim = j.find("limit")
        if lim is not None and lim.get("velocity") is not None:
            try:
                v = float(lim.get("velocity", "nan"))
            except ValueError:
                continue
            if v > 0:
                out[j.get("name", "")] = v
    return out


# --- geometry helpers ----------------------------------------------------------------


def _subtree(m: mujoco.MjModel, root: int) -> set[int]:
    out = {root}
    for b in range(root + 1, m.nbody):
        if int(m.body_parentid[b]) in out:
            out.add(b)
    return out


def _xz(v: np.ndarray) -> np.ndarray:
    return np.array([v[0], v[2]])


def _world_inertia(m: mujoco.MjModel, d: mujoco.MjData, b: int) -> np.ndarray:
    r = d.ximat[b].reshape(3, 3)
    return r @ np.diag(m.body_inertia[b]) @ r.T


def _group(m: mujoco.MjModel, d: mujoco.MjData, bodies: set[int]) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, CoM, inertia about the CoM in world axes) of a set of bodies."""
    mass = float(sum(m.body_mass[b] for b in bodies))
    if mass <= 0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    com = sum(m.body_mass[b] * d.xipos[b] for b in bodies) / mass
    inertia = np.zeros((3, 3))
    for b in bodies:
        r = d.xipos[b] - com
        inertia += _world_inertia(m, d, b) + m.body_mass[b] * (np.dot(r, r) * np.eye(3) - np.outer(r, r))
    return mass, com, inertia


def _pitch_inertia(m: mujoco.MjModel, d: mujoco.MjData, bodies: set[int], point: np.ndarray) -> float:
    """Inertia (kg m^2) of ``bodies`` about the y axis through ``point``."""
    total = 0.0
    for b in bodies:
        r = _xz(d.xipos[b] - point)
        total += float(_world_inertia(m, d, b)[1, 1] + m.body_mass[b] * np.dot(r, r))
    return total


# --- joints --------------------------------------------------------------------------


def _hinges(m: mujoco.MjModel) -> list[int]:
    return [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]


def _joint_id(m: mujoco.MjModel, name: str, key: str) -> int:
    j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
    if j < 0:
        names = ", ".join(m.joint(i).name for i in _hinges(m)) or "none"
        raise InputError(f"--map {key}={name}: no joint named {name!r}; hinge joints: {names}")
    if m.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
        raise InputError(f"--map {key}={name}: joint {name!r} is not a revolute (hinge) joint")
    return j


def _ancestor_hinges(m: mujoco.MjModel, j: int) -> list[int]:
    """Hinge joints on the path from joint ``j``'s body up to the world, nearest first."""
    out: list[int] = []
    b = int(m.body_parentid[m.jnt_bodyid[j]])
    while b > 0:
        start, num = int(m.body_jntadr[b]), int(m.body_jntnum[b])
        out.extend(
            k for k in range(start + num - 1, start - 1, -1) if m.jnt_type[k] == mujoco.mjtJoint.mjJNT_HINGE
        )
        b = int(m.body_parentid[b])
    return out


def _leaf_wheels(m: mujoco.MjModel) -> list[int]:
    """Hinges with no joint below them whose links carry a cylinder geom."""
    out = []
    for j in _hinges(m):
        below = _subtree(m, int(m.jnt_bodyid[j]))
        if any(int(m.jnt_bodyid[k]) in below for k in range(m.njnt) if k != j):
            continue
        if any(
            int(m.geom_bodyid[g]) in below and m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER
            for g in range(m.ngeom)
        ):
            out.append(j)
    return out


def _find_joints(
    m: mujoco.MjModel, d: mujoco.MjData, mapping: dict[str, str]
) -> tuple[dict[str, dict[str, int]], list[str]]:
    notes: list[str] = []
    for key in mapping:
        if key not in MAP_KEYS:
            raise InputError(f"--map {key}=...: unknown key; valid keys: {', '.join(MAP_KEYS)}")
    given = {k: _joint_id(m, v, k) for k, v in mapping.items()}
    wheels = [given[f"wheel_{s}"] for s in SIDES if f"wheel_{s}" in given]
    if len(wheels) < 2:
        named = [j for j in _hinges(m) if "wheel" in m.joint(j).name.lower() and j not in wheels]
        if len(wheels) + len(named) != 2:  # no names to go by: the last hinges, turning a cylinder
            leaves = [j for j in _leaf_wheels(m) if j not in wheels]
            if len(wheels) + len(leaves) == 2:
                named = leaves
                notes.append(
                    "wheel joints (no hinge named *wheel*): the last hinges of their chains, each "
                    "turning a cylinder: " + ", ".join(m.joint(j).name for j in leaves)
                )
        wheels += named
    if len(wheels) != 2:
        names = ", ".join(m.joint(i).name for i in _hinges(m)) or "none"
        raise InputError(
            f"found {len(wheels)} wheel joints (hinges named *wheel*), need 2; name them with "
            f"--map wheel_left=JOINT --map wheel_right=JOINT (hinge joints: {names})"
        )
    # left is +y: the wheel whose body sits at the larger y
    wheels.sort(key=lambda j: -float(d.xanchor[j][1]))
    for side, j in zip(SIDES, wheels, strict=True):
        key = f"wheel_{side}"
        if key in given and given[key] != j:
            raise InputError(
                f"--map {key}={m.joint(given[key]).name}: that wheel is on the "
                f"{'right' if side == 'left' else 'left'} (left is +y)"
            )
    found: dict[str, dict[str, int]] = {}
    for side, w in zip(SIDES, wheels, strict=True):
        axis = d.xaxis[w]
        chain = _ancestor_hinges(m, w)
        parallel = [k for k in chain if abs(float(np.dot(d.xaxis[k], axis))) >= PARALLEL]
        roles = {"wheel": w}
        for role, idx in (("knee", 0), ("hip", 1)):
            key = f"{role}_{side}"
            if key in given:
                roles[role] = given[key]
            elif len(parallel) > idx:
                roles[role] = parallel[idx]
            else:
                raise InputError(
                    f"no {role} joint found above {m.joint(w).name} (a hinge parallel to the wheel "
                    f"axis); name it with --map {key}=JOINT"
                )
        if roles["hip"] == roles["knee"]:
            raise InputError(f"{side} leg: hip and knee are the same joint {m.joint(roles['hip']).name}")
        for k in chain:
            if k not in roles.values() and chain.index(k) < len(chain):
                above_hip = chain.index(k) > chain.index(roles["hip"]) if roles["hip"] in chain else True
                what = "above the hip" if above_hip else "inside the leg"
                notes.append(
                    f"locked {m.joint(k).name} at 0 ({side} leg, {what}): "
                    "its links move with the link above it"
                )
        found[side] = roles
    return found, notes


# --- the lumping ---------------------------------------------------------------------


def _cylinder(
    m: mujoco.MjModel, d: mujoco.MjData, bodies: set[int], wheel: tuple[float, float] | None = None
) -> tuple[float, float, np.ndarray]:
    """(radius, width, centre) of the largest cylinder (or sphere) among ``bodies``' geoms."""
    best: tuple[float, float, np.ndarray] | None = None
    for g in range(m.ngeom):
        if int(m.geom_bodyid[g]) not in bodies:
            continue
        t = m.geom_type[g]
        if t == mujoco.mjtGeom.mjGEOM_CYLINDER:
            cand = (float(m.geom_size[g][0]), 2 * float(m.geom_size[g][1]), d.geom_xpos[g].copy())
        elif t == mujoco.mjtGeom.mjGEOM_SPHERE:
            cand = (float(m.geom_size[g][0]), float(m.geom_size[g][0]), d.geom_xpos[g].copy())
        else:
            continue
        if best is None or cand[0] > best[0]:
            best = cand
    if wheel is not None:  # given: the radius and width; the centre from the geoms or the links
        if best is not None:
            return wheel[0], wheel[1], best[2]
        mass = sum(m.body_mass[b] for b in bodies)
        centre = sum(m.body_mass[b] * d.xipos[b] for b in bodies) / mass if mass > 0 else d.xpos[min(bodies)]
        return wheel[0], wheel[1], np.asarray(centre)
    if best is None:
        raise InputError(
            "no wheel cylinder found: the wheel links have no cylinder (or sphere) geom "
            "to read the radius from (a mesh wheel?); give it with --wheel-radius R --wheel-width W"
        )
    return best


def _fraction(point: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    seg = _xz(b - a)
    return float(np.dot(_xz(point - a), seg) / np.dot(seg, seg))


def _leg(
    m: mujoco.MjModel, d: mujoco.MjData, roles: dict[str, int], wheel_size: tuple[float, float] | None = None
) -> tuple[LegImport, set[int]]:
    hip, knee, wheel = (roles[r] for r in ROLES)
    b_hip, b_knee, b_wheel = (int(m.jnt_bodyid[j]) for j in (hip, knee, wheel))
    leg_bodies = _subtree(m, b_hip)
    knee_bodies = _subtree(m, b_knee)
    wheel_bodies = _subtree(m, b_wheel)
    if not (wheel_bodies <= knee_bodies <= leg_bodies) or b_knee == b_hip or b_wheel == b_knee:
        raise InputError(
            f"joints {m.joint(hip).name}, {m.joint(knee).name}, {m.joint(wheel).name} are not a "
            "serial hip -> knee -> wheel chain"
        )
    p_hip, p_knee = d.xanchor[hip].copy(), d.xanchor[knee].copy()
    radius, width, centre = _cylinder(m, d, wheel_bodies, wheel_size)
    p_axle = d.xanchor[wheel].copy()
    p_axle[1] = centre[1]  # the wheel joint's anchor may sit anywhere on its axis
    l1 = float(np.linalg.norm(_xz(p_knee - p_hip)))
    l2 = float(np.linalg.norm(_xz(p_axle - p_knee)))
    if l1 <= 1e-4 or l2 <= 1e-4:
        raise InputError(
            f"{m.joint(hip).name} -> {m.joint(knee).name} -> {m.joint(wheel).name}: a link of "
            f"zero length (thigh {l1:.4f} m, calf {l2:.4f} m)"
        )
    thigh = leg_bodies - knee_bodies
    calf = knee_bodies - wheel_bodies
    m_hip = m_knee = m_calf = m_axle = 0.0
    for b in thigh:
        s = min(max(_fraction(d.xipos[b], p_hip, p_knee), 0.0), 1.0)
        m_hip += (1 - s) * m.body_mass[b]
        m_knee += s * m.body_mass[b]
    for b in calf:
        s = _fraction(d.xipos[b], p_knee, p_axle)
        if s >= AXLE_FRACTION:
            m_axle += m.body_mass[b]
            continue
        s = min(max(s, 0.0), 1.0)
        m_knee += (1 - s) * m.body_mass[b]
        m_calf += s * m.body_mass[b]
    # Links kept whole: parts at the knee or the axle are lumped there, the rest is the link.
    link_t = {b for b in thigh if _fraction(d.xipos[b], p_hip, p_knee) < AXLE_FRACTION}
    link_c = {b for b in calf if 1 - AXLE_FRACTION < _fraction(d.xipos[b], p_knee, p_axle) < AXLE_FRACTION}
    at_axle = {b for b in calf if _fraction(d.xipos[b], p_knee, p_axle) >= AXLE_FRACTION}
    knee_parts = float(sum(m.body_mass[b] for b in (thigh - link_t) | (calf - link_c - at_axle)))

    def link(bodies: set[int], a: np.ndarray, b: np.ndarray, length: float) -> tuple[float, float, float]:
        mass = float(sum(m.body_mass[k] for k in bodies))
        if mass <= 0:
            return 0.0, 0.0, 0.0
        c = sum(m.body_mass[k] * _fraction(d.xipos[k], a, b) for k in bodies) / mass * length
        c = min(max(float(c), 0.0), length)
        return mass, c, max(_pitch_inertia(m, d, bodies, a) - mass * c * c, 0.0)

    thigh_link = link(link_t, p_hip, p_knee, l1)
    calf_link = link(link_c, p_knee, p_axle, l2)
    v1, v2 = _xz(p_knee - p_hip), _xz(p_axle - p_knee)
    phi1, phi2 = math.atan2(-v1[0], -v1[1]), math.atan2(-v2[0], -v2[1])
    m_wheel, _, i_wheel = _group(m, d, wheel_bodies)
    axis = d.xaxis[wheel]
    spin = float(axis @ i_wheel @ axis)
    real = _pitch_inertia(m, d, thigh | calf, p_hip)
    lumped = m_knee * l1**2 + (m_calf + m_axle) * (l1 + l2) ** 2
    names = {r: m.joint(j).name for r, j in roles.items()}
    return (
        LegImport(
            names,
            l1,
            l2,
            float(m_hip),
            float(m_knee),
            float(m_calf),
            float(m_axle),
            m_wheel,
            radius,
            width,
            spin,
            float(centre[1]),
            real,
            lumped,
            phi1,
            phi2 - phi1,
            thigh_link,
            calf_link,
            knee_parts,
            float(sum(m.body_mass[b] for b in at_axle)),
        ),
        leg_bodies,
    )


def _range(m: mujoco.MjModel, d: mujoco.MjData, j: int, zero: float = 0.0) -> tuple[float, float] | None:
    """The joint's range in the contract's convention (angle about +y, from the straight leg;
    ``zero`` is the contract's angle at the source's zero), or None if unlimited."""
    if not m.jnt_limited[j]:
        return None
    lo, hi = (float(x) for x in m.jnt_range[j])
    if float(d.xaxis[j][1]) < 0:
        lo, hi = -hi, -lo
    return lo + zero, hi + zero


def _min_length(
    l1: float, l2: float, knee: tuple[float, float] | None, hip: tuple[float, float] | None
) -> float:
    """Shortest hip-to-axle distance with the knee within its stop and the hip->axle line
    vertical within the hip's stop (knees forward: bend > 0)."""
    lo_bend, hi_bend = (0.0, math.pi) if knee is None else (max(knee[0], 0.0), min(knee[1], math.pi))
    if hi_bend <= lo_bend:  # a knee that bends only backward: mirror it
        lo_bend, hi_bend = max(-knee[1], 0.0) if knee else 0.0, min(-knee[0], math.pi) if knee else math.pi
        hip = None if hip is None else (-hip[1], -hip[0])
    best = math.hypot(l1 + l2 * math.cos(lo_bend), l2 * math.sin(lo_bend))
    n = 2000
    for i in range(n + 1):
        q = lo_bend + (hi_bend - lo_bend) * i / n
        offset = math.atan2(l2 * math.sin(q), l1 + l2 * math.cos(q))
        if hip is not None and not (hip[0] <= -offset <= hip[1]):
            continue
        best = min(best, math.hypot(l1 + l2 * math.cos(q), l2 * math.sin(q)))
    return best


def _effort(m: mujoco.MjModel, j: int) -> float | None:
    """Torque limit of joint ``j`` (N·m): its actuatorfrcrange, else its actuators' force range."""
    if m.jnt_actfrclimited[j]:
        return float(max(abs(x) for x in m.jnt_actfrcrange[j]))
    best = None
    for a in range(m.nu):
        if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT and int(m.actuator_trnid[a][0]) == j:
            gear = abs(float(m.actuator_gear[a][0]))
            if m.actuator_forcelimited[a]:
                lim = max(abs(x) for x in m.actuator_forcerange[a])
            elif m.actuator_ctrllimited[a]:
                lim = gear * max(abs(x) for x in m.actuator_ctrlrange[a])
            else:
                continue
            best = lim if best is None else max(best, lim)
    return best


def _r(x: float, digits: int = 5) -> float:
    """Round to ``digits`` significant digits (a readable TOML)."""
    if x == 0 or not math.isfinite(x):
        return x
    return round(x, digits - 1 - int(math.floor(math.log10(abs(x)))))


CONTRACTS = ("basic", "rich", "full")


def _rich_fields(
    imp_legs: dict[str, LegImport],
    body_com_x: float,
    size_z: float,
    knee_rng: tuple[float, float] | None,
    hip_rng: tuple[float, float] | None,
    backward: bool,
    armature: dict[str, float],
    full: bool,
) -> dict[str, dict[str, Any]]:
    """The richer contract's fields the source has, by section."""

    def avg(attr: str) -> float:
        return float(np.mean([getattr(leg, attr) for leg in imp_legs.values()]))

    out: dict[str, dict[str, Any]] = {"body": {}, "leg": {}, "wheel": {}, "actuators": {}}
    if full and abs(body_com_x) >= 1e-4:
        out["body"]["com_offset"] = [_r(body_com_x), _r(size_z / 2)]
    if backward:
        out["leg"]["knee_direction"] = "backward"
    if knee_rng is not None:
        bend = (-knee_rng[1], -knee_rng[0]) if backward else knee_rng
        rng = (max(bend[0], KNEE_RANGE[0]), min(bend[1], KNEE_RANGE[1]))
        if rng[0] < rng[1] and rng != KNEE_RANGE:
            out["leg"]["knee_range"] = [_r(rng[0]), _r(rng[1])]
    if hip_rng is not None:
        out["leg"]["hip_range"] = [_r(hip_rng[0]), _r(hip_rng[1])]
    if full:
        for part in ("thigh", "calf"):
            mass, com, inertia = (
                float(np.mean([getattr(leg, f"{part}_link")[i] for leg in imp_legs.values()]))
                for i in range(3)
            )
            out["leg"][f"{part}_mass"] = _r(mass)
            out["leg"][f"{part}_com"] = _r(com)
            out["leg"][f"{part}_inertia"] = _r(inertia)
        out["leg"]["knee_motor_mass"] = _r(avg("knee_parts"))
        out["wheel"]["axle_mass"] = _r(avg("axle_parts"))
    out["wheel"]["inertia"] = _r(avg("wheel_spin_inertia"))
    for role, value in armature.items():
        if value > 0:
            out["actuators"][f"{role}_armature"] = _r(value)
    return {k: v for k, v in out.items() if v}


def import_model(
    path: str | Path,
    mapping: dict[str, str] | None = None,
    contract: str = "rich",
    wheel: tuple[float, float] | None = None,
) -> Imported:
    """Read a URDF or MJCF file and lump it into a :class:`RobotSpec`.

    Args:
        path: a ``.urdf`` or MuJoCo ``.xml`` file.
        mapping: joint names by role, keys in :data:`MAP_KEYS` (``hip_left``, ...).
        contract: ``"basic"``: today's contract only (point masses, uniform disc wheel, no
            stops); ``"rich"``: also the optional fields the source has that keep the
            lumped masses (hip/knee ranges, knee direction, wheel inertia, armature);
            ``"full"``: as rich, and the body CoM's forward offset from the hips, and the
            thigh and calf kept as links (mass, CoM, inertia) with the knee and axle parts
            lumped there: the leg's inertia about the hip is kept too. (Measured: the
            controller does not yet balance every offset; Upkie's full import falls in
            ``stand``, its rich import stands.)
        wheel: ``(radius, width)`` (m) of the wheels, for sources whose wheels are meshes;
            None: read from the largest cylinder (or sphere) turning with the wheel joint.

    Returns:
        The spec and an account of the lumping (:class:`Imported`).

    Raises:
        InputError: the file is missing or unreadable, or no wheeled two-link legs are found.
    """
    p = Path(path)
    m, notes = _load(p)
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    found, joint_notes = _find_joints(m, d, mapping or {})
    notes += joint_notes
    legs: dict[str, LegImport] = {}
    leg_bodies: set[int] = set()
    for side in SIDES:
        leg, bodies = _leg(m, d, found[side], wheel)
        legs[side] = leg
        leg_bodies |= bodies
    # The robot: the subtree of the world's child that holds both legs.
    root = int(m.jnt_bodyid[found["left"]["hip"]])
    while int(m.body_parentid[root]) != 0:
        root = int(m.body_parentid[root])
    robot_bodies = _subtree(m, root)
    if not leg_bodies <= robot_bodies:
        raise InputError("the two legs do not hang from one base body")
    others = [b for b in range(1, m.nbody) if b not in robot_bodies and m.body_mass[b] > 0]
    if others:
        notes.append(
            f"dropped {len(others)} bodies that are not part of the robot: "
            + ", ".join(m.body(b).name for b in others)
        )
    body_bodies = robot_bodies - leg_bodies
    for j in range(m.njnt):
        if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            notes.append(
                f"dropped the floating-base joint {m.joint(j).name or '(free)'}: the model adds its own"
            )
        elif int(m.jnt_bodyid[j]) in body_bodies and m.jnt_type[j] != mujoco.mjtJoint.mjJNT_FREE:
            if not any(n.startswith(f"locked {m.joint(j).name} ") for n in notes):
                notes.append(f"locked {m.joint(j).name} at 0: its links go to the body")

    mb, cb, ib = _group(m, d, body_bodies)
    lf, rt = legs["left"], legs["right"]
    hip_z = 0.5 * float(d.xanchor[found["left"]["hip"]][2] + d.xanchor[found["right"]["hip"]][2])
    hip_x = 0.5 * float(d.xanchor[found["left"]["hip"]][0] + d.xanchor[found["right"]["hip"]][0])
    height = float(cb[2]) - hip_z
    size_z = 2 * height
    if size_z <= 0.005:
        notes.append(
            f"the body's CoM is {height:+.4f} m above the hip axis; the contract puts the hips at the "
            "body's bottom face: body height set to 0.01 m"
        )
        size_z = 0.01

    def side_len(i_axis: float) -> float:
        sq = 12 * i_axis / mb - size_z**2
        return math.sqrt(sq) if sq > 1e-6 else 0.01

    size_x, size_y = side_len(float(ib[1, 1])), side_len(float(ib[0, 0]))
    notes.append(
        f"body {mb:.4f} kg: {len(body_bodies)} links; CoM {height:.4f} m above the hip axis and "
        f"{float(cb[0]) - hip_x:+.4f} m ahead of it ([body] com_offset, with --contract full); box "
        f"{size_x:.4f} x {size_y:.4f} x {size_z:.4f} m keeps its pitch and roll inertia "
        f"({ib[1, 1]:.5g}, {ib[0, 0]:.5g} kg m^2)"
    )

    def avg(attr: str) -> float:
        return 0.5 * (getattr(lf, attr) + getattr(rt, attr))

    for side, leg in legs.items():
        notes.append(
            f"{side} leg ({leg.joints['hip']}, {leg.joints['knee']}, {leg.joints['wheel']}): "
            f"thigh {leg.thigh_length:.4f} m, calf {leg.calf_length:.4f} m; thigh "
            f"{leg.thigh_mass:.4f} kg at the hip, knee {leg.knee_motor_mass:.4f} kg, calf "
            f"{leg.calf_mass:.4f} + axle {leg.axle_mass:.4f} kg at the axle, wheel "
            f"{leg.wheel_mass:.4f} kg; leg inertia about the hip {leg.inertia_about_hip:.5g} kg m^2 "
            f"(lumped: {leg.lumped_inertia_about_hip:.5g}, "
            f"{100 * (leg.lumped_inertia_about_hip / leg.inertia_about_hip - 1):+.1f} %)"
        )
    for attr in (
        "thigh_length",
        "calf_length",
        "thigh_mass",
        "knee_motor_mass",
        "calf_mass",
        "axle_mass",
        "wheel_mass",
    ):
        a, b = getattr(lf, attr), getattr(rt, attr)
        if abs(a - b) > 0.01 * max(abs(a), abs(b), 1e-9):
            notes.append(
                f"the legs differ in {attr} ({a:.4g} left, {b:.4g} right): the contract takes their mean"
            )

    # Limits, from the left leg (the contract's legs are equal).
    jl = {r: found["left"][r] for r in ROLES}
    knee_rng = _range(m, d, jl["knee"], avg("knee_zero"))
    hip_rng = _range(m, d, jl["hip"], avg("hip_zero"))
    backward = knee_rng is not None and knee_rng[1] <= 1e-9 and knee_rng[0] < -1e-9
    l1, l2 = avg("thigh_length"), avg("calf_length")
    min_len = _min_length(l1, l2, knee_rng, hip_rng)
    floor = max(abs(l1 - l2) * 1.02 + 1e-4, avg("wheel_radius"))
    if min_len < floor:
        notes.append(f"min_length {min_len:.4f} m raised to {floor:.4f} m (the contract's floor)")
        min_len = floor
    vel = _urdf_velocity_limits(p)
    efforts: dict[str, float] = {}
    for role in ROLES:
        vals = [_effort(m, found[s][role]) for s in SIDES]
        known = [v for v in vals if v is not None]
        if known:
            efforts[role] = min(known)
        else:
            efforts[role] = getattr(robot_mod.Actuators(), f"{role}_torque_limit")
            notes.append(f"no torque limit on the {role} joints: the default robot's {efforts[role]:g} N·m")
    speeds = [
        vel[m.joint(found[s][r]).name]
        for s in SIDES
        for r in ("hip", "knee")
        if m.joint(found[s][r]).name in vel
    ]
    speed = min(speeds) if speeds else math.inf
    if not speeds:
        notes.append("no hip/knee velocity limit in the source: joint_speed_limit = inf")

    def dof(attr: str, role: str) -> float:
        return float(np.mean([getattr(m, attr)[m.jnt_dofadr[found[s][role]]] for s in SIDES]))

    arm = {r: dof("dof_armature", r) for r in ROLES}
    if any(v > 0 for v in arm.values()) and contract == "basic":
        notes.append(
            "dropped the rotor inertia (armature; not in the basic contract): "
            + ", ".join(f"{r} {v:g}" for r, v in arm.items())
            + " kg m^2"
        )
    friction = max(dof("dof_frictionloss", "hip"), dof("dof_frictionloss", "knee"))
    disc = 0.5 * avg("wheel_mass") * avg("wheel_radius") ** 2
    notes.append(
        f"wheel spin inertia {avg('wheel_spin_inertia'):.5g} kg m^2 (the contract's uniform disc: {disc:.5g})"
    )
    if knee_rng is not None:
        notes.append(
            f"knee range {knee_rng[0]:+.3f} .. {knee_rng[1]:+.3f} rad, hip range "
            + (f"{hip_rng[0]:+.3f} .. {hip_rng[1]:+.3f} rad" if hip_rng else "unlimited")
            + f": min_length {min_len:.4f} m"
        )

    if contract not in CONTRACTS:
        raise InputError(f"contract must be one of {', '.join(CONTRACTS)}, got {contract!r}")
    data: dict[str, dict[str, Any]] = {
        "body": {"mass": _r(mb), "size": [_r(size_x), _r(size_y), _r(size_z)]},
        "leg": {
            "thigh_length": _r(l1),
            "calf_length": _r(l2),
            "thigh_mass": _r(avg("thigh_mass")),
            "calf_mass": _r(avg("calf_mass")),
            "knee_motor_mass": _r(avg("knee_motor_mass")),
            "hip_spacing": _r(abs(lf.wheel_y - rt.wheel_y)),
            "min_length": _r(min_len),
        },
        "wheel": {
            "radius": _r(avg("wheel_radius")),
            "width": _r(avg("wheel_width")),
            "mass": _r(avg("wheel_mass")),
            "axle_mass": _r(avg("axle_mass")),
        },
        "actuators": {
            "hip_torque_limit": _r(efforts["hip"]),
            "knee_torque_limit": _r(efforts["knee"]),
            "wheel_torque_limit": _r(efforts["wheel"]),
            "joint_speed_limit": _r(speed),
            "hip_damping": _r(dof("dof_damping", "hip")),
            "knee_damping": _r(dof("dof_damping", "knee")),
            "wheel_damping": _r(dof("dof_damping", "wheel")),
            "joint_friction": _r(friction),
        },
    }
    if contract != "basic":
        rich = _rich_fields(
            imp_legs=legs,
            body_com_x=float(cb[0]) - hip_x,
            size_z=size_z,
            knee_rng=knee_rng,
            hip_rng=hip_rng,
            backward=backward,
            armature=arm,
            full=contract == "full",
        )
        for section, values in rich.items():
            data[section].update(values)
        notes.append(
            "optional fields filled: "
            + ", ".join(f"[{sec}] {k}" for sec, vals in rich.items() for k in vals)
            + (
                ""
                if contract == "full"
                else f" (--contract full also writes the body CoM's offset, {float(cb[0]) - hip_x:+.4f} m "
                "ahead of the hips, and the thigh and calf as links)"
            )
        )
    spec = robot_mod.from_dict(data)
    # Whole robot, straight legs: mass and CoM height above the axles.
    mass_all, com_all, _ = _group(m, d, robot_bodies)
    axle_z = 0.5 * float(d.xanchor[found["left"]["wheel"]][2] + d.xanchor[found["right"]["wheel"]][2])
    return Imported(
        spec=spec,
        legs=legs,
        source_mass=mass_all,
        source_com_height=float(com_all[2]) - axle_z,
        body_com_x=float(cb[0]) - hip_x,
        notes=notes,
    )


def toml_text(imp: Imported, source: str) -> str:
    """The spec's TOML with a header that says where it came from and how it was lumped."""
    lines = [f"# Imported from {source} by `wheeljump robot import`.", "#"]
    lines += [f"# {n}" for n in imp.notes]
    lines += [
        f"# Source: {imp.source_mass:.4f} kg; this spec totals {imp.spec.total_mass:.4f} kg.",
        "",
    ]
    return "\n".join(lines) + robot_mod.dumps(imp.spec)
