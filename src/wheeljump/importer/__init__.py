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
``<limit>`` elements). The richer contracts also take each group's smallest URDF
``velocity`` as its no-load speed where it differs from that (a wheel's, say); neither
format has a peak torque or a derating speed, so each torque-speed curve falls linearly
from the effort limit at rest to zero at the no-load speed. Damping and dry friction are the joints'.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from wheeljump import robot as robot_mod
from wheeljump.errors import InputError

from ._joints import MAP_KEYS, PARALLEL, ROLES, SIDES, _find_joints
from ._lump import AXLE_FRACTION, CONTRACTS, _effort, _leg, _min_length, _r, _range, _rich_fields
from ._model import _group, _load, _subtree, _urdf_velocity_limits
from ._report import Imported, LegImport, toml_text

__all__ = [
    "AXLE_FRACTION",
    "CONTRACTS",
    "MAP_KEYS",
    "PARALLEL",
    "ROLES",
    "SIDES",
    "Imported",
    "LegImport",
    "import_model",
    "toml_text",
]


def _envelope_notes(leg: dict[str, Any], calf_length: float, wheel_radius: float) -> list[str]:
    """What the legs' collision envelopes hold: their points and, for the calf, how far its
    parts reach from the axle against the tyre's radius (past it, they can touch the floor)."""
    notes = []
    for part in ("thigh", "calf"):
        points = leg.get(f"{part}_envelope", [])
        if not points:
            continue
        text = f"{part} envelope: {len(points)} points from its collision geoms"
        lower = [(a, f, r) for a, f, r in points if a > 0.5 * calf_length]  # the calf's lower half
        if part == "calf" and lower:
            reach = max(math.hypot(a - calf_length, f) + r for a, f, r in lower)
            text += (
                f"; its lower half reaches {1000 * reach:.1f} mm from the axle (the tyre's "
                f"radius: {1000 * wheel_radius:.1f} mm)"
            )
        notes.append(text)
    return notes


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
    names = {role: [m.joint(found[s][role]).name for s in SIDES] for role in ROLES}
    # rad/s, each group's smallest URDF velocity limit: its no-load speed
    no_load = {
        role: min(vel[n] for n in ns if n in vel) for role, ns in names.items() if any(n in vel for n in ns)
    }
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
            no_load={
                role: v for role, v in no_load.items() if v != (math.inf if role == "wheel" else _r(speed))
            },
        )
        for section, values in rich.items():
            data[section].update(values)
        notes += _envelope_notes(data["leg"], avg("calf_length"), avg("wheel_radius"))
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
    notes.append(
        "torque-speed curves (no peak torque or derating speed in the source): each group's torque "
        "falls linearly from its limit at rest to zero at "
        + ", ".join(f"{role} {spec.actuators.torque_speed(role).no_load_speed:g}" for role in ROLES)
        + " rad/s"
    )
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
