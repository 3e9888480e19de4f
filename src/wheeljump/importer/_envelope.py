"""The legs' collision envelope: each link's collision geoms, as MuJoCo compiled them, in the
link's sagittal plane (``[leg] thigh_envelope``, ``calf_envelope``; see :class:`wheeljump.robot.Leg`).

Each geom becomes a set of sphere-swept points projected on the x-z plane (the lateral
offset dropped: a part beside the wheel reaches the floor as if it were under it): a box its
corners (radius 0), a sphere its centre and radius, a capsule its two ends and radius, a
cylinder across the leg (its axis along y) its centre and radius, one along it (its axis
in the x-z plane) the corners of its rectangle, any other its rims at :data:`RIM_POINTS`
points (with the chord's sag as their radius), an ellipsoid its
centre and largest semi-axis, a mesh its vertices (MuJoCo collides with their convex hull).
The points of radius 0 are then reduced to their convex hull in the plane.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

RIM_POINTS = 24  # points on each rim of a cylinder not across the leg


def _geom_points(m: mujoco.MjModel, d: mujoco.MjData, g: int) -> list[tuple[np.ndarray, float]]:
    """(world point, radius m) of one collision geom."""
    t, size = m.geom_type[g], m.geom_size[g]
    c, rot = d.geom_xpos[g].copy(), d.geom_xmat[g].reshape(3, 3)
    axes = [rot[:, i] for i in range(3)]
    if t == mujoco.mjtGeom.mjGEOM_SPHERE:
        return [(c, float(size[0]))]
    if t == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
        return [(c, float(max(size)))]
    if t == mujoco.mjtGeom.mjGEOM_CAPSULE:
        return [(c + s * float(size[1]) * axes[2], float(size[0])) for s in (-1.0, 1.0)]
    if t == mujoco.mjtGeom.mjGEOM_BOX:
        return [
            (c + sx * size[0] * axes[0] + sy * size[1] * axes[1] + sz * size[2] * axes[2], 0.0)
            for sx in (-1, 1)
            for sy in (-1, 1)
            for sz in (-1, 1)
        ]
    if t == mujoco.mjtGeom.mjGEOM_CYLINDER:
        r, h = float(size[0]), float(size[1])
        axis = axes[2]
        if abs(float(axis[1])) > 1.0 - 1e-9:  # across the leg: a disc in the plane
            return [(c, r)]
        if abs(float(axis[1])) < 1e-9:  # in the plane: a rectangle, its corners
            w = np.cross(np.array([0.0, 1.0, 0.0]), axis)
            return [(c + s * h * axis + u * r * w, 0.0) for s in (-1.0, 1.0) for u in (-1.0, 1.0)]
        sag = r * (1.0 - math.cos(math.pi / RIM_POINTS))  # m, the most a rim's chord cuts in
        angles = np.linspace(0.0, 2.0 * math.pi, RIM_POINTS, endpoint=False)
        return [
            (c + s * h * axis + r * (math.cos(a) * axes[0] + math.sin(a) * axes[1]), sag)
            for s in (-1.0, 1.0)
            for a in angles
        ]
    if t == mujoco.mjtGeom.mjGEOM_MESH:
        mesh = int(m.geom_dataid[g])
        start, count = int(m.mesh_vertadr[mesh]), int(m.mesh_vertnum[mesh])
        verts = np.asarray(m.mesh_vert[start : start + count], dtype=float)
        return [(c + rot @ v, 0.0) for v in verts]
    return []  # planes and height fields are scenery, not a robot's parts


def _hull(points: np.ndarray) -> np.ndarray:
    """The convex hull's vertices of 2-D points (Andrew's monotone chain), counter-clockwise."""
    pts = sorted({(float(x), float(y)) for x, y in points})
    if len(pts) <= 2:
        return np.array(pts).reshape(-1, 2)

    def half(seq: list[tuple[float, float]]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > 1e-15:
                    break
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def link_envelope(
    m: mujoco.MjModel,
    d: mujoco.MjData,
    bodies: set[int],
    origin: np.ndarray,
    tip: np.ndarray,
    digits: int = 5,
) -> list[tuple[float, float, float]]:
    """The collision envelope of ``bodies`` (their collision geoms) in the frame of the link
    from ``origin`` (its proximal joint) to ``tip`` (its distal one): [along, forward, radius]
    points (m, rounded to ``digits`` decimals), forward being +x when the link hangs down."""
    span = np.array([tip[0] - origin[0], tip[2] - origin[2]])
    along = span / np.linalg.norm(span)
    across = np.array([-along[1], along[0]])  # (1, 0) for a link that hangs straight down
    flat: list[np.ndarray] = []
    round_: set[tuple[float, float, float]] = set()
    for g in range(m.ngeom):
        if int(m.geom_bodyid[g]) not in bodies or not (m.geom_contype[g] or m.geom_conaffinity[g]):
            continue
        for p, radius in _geom_points(m, d, g):
            rel = np.array([p[0] - origin[0], p[2] - origin[2]])
            a, f = float(rel @ along), float(rel @ across)
            if radius > 0:
                round_.add((round(a, digits), round(f, digits), round(radius, digits)))
            else:
                flat.append(np.array([a, f]))
    return merged([[(a, f, 0.0) for a, f in flat], sorted(round_)], digits)


def merged(
    envelopes: list[list[tuple[float, float, float]]], digits: int = 5
) -> list[tuple[float, float, float]]:
    """One envelope covering all of ``envelopes`` (each leg's, say): the convex hull of their
    points of radius 0 and every other point, rounded to ``digits`` decimals, sorted."""
    flat = np.array([(a, f) for env in envelopes for a, f, r in env if r == 0]).reshape(-1, 2)
    others = {
        (round(a, digits), round(f, digits), round(r, digits))
        for env in envelopes
        for a, f, r in env
        if r > 0
    }
    corners = {(round(float(a), digits), round(float(f), digits), 0.0) for a, f in _hull(flat)}
    return sorted(corners | others)
