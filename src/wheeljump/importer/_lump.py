"""Lumping each leg's links into the contract's masses, and the limits and optional fields."""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

from wheeljump.errors import InputError
from wheeljump.robot import KNEE_RANGE

from ._envelope import link_envelope, merged
from ._joints import ROLES
from ._model import _group, _pitch_inertia, _subtree, _xz
from ._report import LegImport

AXLE_FRACTION = 0.85  # a calf link whose CoM lies this far along knee->axle is at the axle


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
            tuple(link_envelope(m, d, thigh, p_hip, p_knee)),
            tuple(link_envelope(m, d, calf, p_knee, p_axle)),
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
    no_load: dict[str, float],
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
    for part in ("thigh", "calf"):
        envelope = merged([list(getattr(leg, f"{part}_envelope")) for leg in imp_legs.values()])
        if envelope:
            out["leg"][f"{part}_envelope"] = [list(point) for point in envelope]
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
    for role, speed in no_load.items():  # rad/s, the group's URDF velocity limit
        out["actuators"][f"{role}_no_load_speed"] = _r(speed)
    return {k: v for k, v in out.items() if v}
