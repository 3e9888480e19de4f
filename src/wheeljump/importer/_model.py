"""Reading and compiling the source (dropping missing meshes), and the body-tree geometry."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

from wheeljump.errors import InputError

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
    com = np.sum([m.body_mass[b] * d.xipos[b] for b in bodies], axis=0) / mass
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
