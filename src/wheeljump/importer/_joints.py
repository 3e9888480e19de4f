"""Finding each leg's hip, knee and wheel joints."""

from __future__ import annotations

import mujoco
import numpy as np

from wheeljump.errors import InputError

from ._model import _subtree

SIDES = ("left", "right")
ROLES = ("hip", "knee", "wheel")
MAP_KEYS = tuple(f"{role}_{side}" for side in SIDES for role in ROLES)
PARALLEL = 0.95  # |cos| between two joint axes for them to count as parallel (pitch joints)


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
