"""A seeded family of valid robots: random wheeled bipeds over the ranges real ones span.

:func:`generate` draws ``n`` robots from a seed; :func:`draw_family` also says how many draws
were redrawn and why; :func:`describe` prints one robot in a line. Pure: no MuJoCo.

**Streams.** Robot ``i`` of seed ``s`` is drawn from its own numpy Generator,
``default_rng(SeedSequence([s, i]))``: the same seed gives the same robots, and robot ``i`` is
the same whatever ``n`` (a family of 200 starts with the family of 8). A draw the spec
validation (:func:`wheeljump.spec_checks.validate`) or this module's own checks refuse is
redrawn from the same stream (so deterministically), and counted.

**Ranges** (each quantity drawn independently of the others unless said; log-uniform where
the range spans about a decade or more, uniform otherwise). They bracket the robots we know
(the paper's 7.8 kg robot, Upkie 5.3 kg, TITA 27.7 kg) with room on both sides; torques are
drawn apart from the masses on purpose, so the family holds robots too weak to jump as well
as strong ones (the control must say so, not the generator hide them); a draw whose drives
cannot carry it standing is no robot and is redrawn (the last item below):

- total mass :data:`TOTAL_MASS` 3-40 kg, log: from a 3 kg toy to a 40 kg service robot.
- body share :data:`BODY_SHARE` 0.3-0.8 of it, uniform: light-bodied (Upkie's knees carry
  26 % of its mass) to body-heavy (TITA's body is 63 %).
- body pitch inertia :data:`BODY_PITCH_INERTIA` 0.005-0.3 kg m² about its CoM, log, within
  the radius of gyration :data:`GYRATION_RADIUS` 0.035-0.2 m (Upkie 0.069, the paper's robot
  0.079, TITA 0.053), so a light body is not a 2 m plank nor a heavy one a lead brick. The
  spec's body is a uniform box (no pitch-inertia field): its x and z sizes give the drawn
  inertia, ``m / 12 (sx² + sz²)``, at an aspect ``sz / sx`` of :data:`BODY_ASPECT` 0.15-2,
  log (TITA 0.16, Upkie 0.41, the paper's 1.53). The hips sit at the box's bottom face (or at
  ``com_offset``), so the aspect also sets how far the body's CoM is above them.
- the rest of the mass, per side: the wheel :data:`WHEEL_MASS` 0.1-2 kg, log (at most
  :data:`WHEEL_MASS_CAP` of the side's non-body mass, so the leg keeps some), then thigh, knee
  motor, calf and axle split by a Dirichlet(2, 2, 2, 2) draw: the totals are exact.
- thigh and calf lengths :data:`LINK_LENGTH` 0.08-0.45 m each, uniform (Upkie 0.17, the
  paper's 0.22, TITA 0.20; 0.45 a large robot's).
- wheel radius :data:`WHEEL_RADIUS` 0.04-0.15 m, uniform (0.05, 0.0925 known); width
  :data:`WHEEL_WIDTH`; hip spacing :data:`HIP_SPACING` (lateral: no part in the pitch).
- ``min_length`` :data:`MIN_LENGTH_SHARE` 0.25-0.45 of the reach (Upkie 0.36, TITA 0.23, the
  paper's 0.23), raised where it must be: above the wheel radius (a tucked wheel clears the
  body, :data:`WHEEL_CLEARANCE` beyond it, and more when ``com_offset`` puts the hips inside
  the box), above the shortest leg the links allow (``|thigh - calf|``) and the knee's stop
  allows. So unequal links or a large wheel give a larger share.
- knee, hip torque limits :data:`LEG_TORQUE` 5-120 N·m, log, each drawn; wheel torque
  :data:`WHEEL_TORQUE` 1-20 N·m, log (Upkie 16/16/1.7, the paper's 35/35/5, TITA 60/60/20).
- joint stops, for the hip and the knee each one of :data:`STOP_MODES`, equally likely:
  ``none`` (no hip stop; the model's knee stops :data:`wheeljump.robot.KNEE_RANGE`),
  ``loose`` (wide stops, as a robot whose joints turn far) or ``tight`` (close around what
  the robot uses). The knee's tight range spans from the bend of ``min_length`` plus
  :data:`KNEE_MARGIN` to the bend of the longest leg, :data:`STRAIGHT_SHARE` 0.93-0.995 of the
  reach (TITA's knee stops at 0.94); the hip's tight range spans the hip
  angles of the squat postures (:func:`wheeljump.kinematics.inverse`: body upright, CoM over
  the axle) over those legs, plus :data:`HIP_MARGIN_TIGHT` each side for the body's pitch in
  balance. A loose or absent knee stop raises ``min_length`` to the leg it folds to. Every
  robot is checked (:func:`stops_allow`): the stops allow every leg from ``min_length`` to the
  longest with the body upright; and its drives must carry it standing and hold it leaning
  (:func:`wheeljump.robot_limits.check`: a robot whose knees or wheels cannot is no wheeled
  biped, and the draw is redrawn, counted with its reason).
- knee direction: forward or backward, equally likely (a backward robot's hip range and body
  CoM offset are written in its own frame; the model mirrors them).
- the richer contract's fields, each set with probability :data:`RICH_SHARE`: ``thigh_com``
  (:data:`THIGH_COM_SHARE` of the thigh from the hip), ``calf_com`` (:data:`CALF_COM_SHARE`
  of the calf from the knee), ``thigh_inertia`` and ``calf_inertia`` (a rod's ``m l² / 12``
  times :data:`LINK_INERTIA_FACTOR`), ``com_offset`` (x :data:`COM_OFFSET_X_SHARE` of the box's
  x size, z :data:`COM_OFFSET_Z_SHARE` of half its height).
- everything else (damping, friction, delay, speed limits, ground, timestep) is the default
  robot's: those are the robustness bench's business.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from dataclasses import dataclass, replace

import numpy as np

from wheeljump import kinematics, leg_range, robot_limits
from wheeljump.errors import InputError
from wheeljump.robot import KNEE_RANGE, Actuators, Body, Leg, RobotSpec, Wheel

Range = tuple[float, float]

TOTAL_MASS: Range = (3.0, 40.0)  # kg, log-uniform
BODY_SHARE: Range = (0.3, 0.8)  # body mass / total mass
BODY_PITCH_INERTIA: Range = (0.005, 0.3)  # kg m^2 about the body's CoM, log-uniform
GYRATION_RADIUS: Range = (0.035, 0.2)  # m, sqrt(inertia / body mass) allowed
BODY_ASPECT: Range = (0.15, 2.0)  # box z size / x size, log-uniform
BODY_WIDTH_SHARE: Range = (0.7, 1.0)  # box y size / hip spacing
WHEEL_MASS: Range = (0.1, 2.0)  # kg, the rotating disc, log-uniform
WHEEL_MASS_CAP = 0.6  # at most this share of a side's non-body mass is its wheel
LEG_MASS_SPLIT = (2.0, 2.0, 2.0, 2.0)  # Dirichlet weights: thigh, knee motor, calf, axle
LINK_LENGTH: Range = (0.08, 0.45)  # m, thigh and calf each
WHEEL_RADIUS: Range = (0.04, 0.15)  # m
WHEEL_WIDTH: Range = (0.02, 0.06)  # m
HIP_SPACING: Range = (0.15, 0.6)  # m, the wheel track
MIN_LENGTH_SHARE: Range = (0.25, 0.45)  # min_length / reach, before its floors
WHEEL_CLEARANCE = 1.1  # min_length >= this x the wheel radius (a tucked wheel clears the body)
LINK_FLOOR = 1.02  # min_length >= this x |thigh - calf| (the spec needs it above, strictly)
STOP_FLOOR = 1.001  # min_length >= this x the leg the knee's stop folds to
LEG_TORQUE: Range = (5.0, 120.0)  # N·m, hip and knee limits, log-uniform
WHEEL_TORQUE: Range = (1.0, 20.0)  # N·m, log-uniform
STOP_MODES = ("none", "loose", "tight")
STRAIGHT_SHARE: Range = (0.93, 0.995)  # tight knee stop: its longest leg / reach
KNEE_MARGIN: Range = (0.03, 0.25)  # rad, tight knee stop beyond the bend of min_length
LOOSE_KNEE_LOW: Range = (0.0, 0.1)  # rad of bend, a loose knee's straight stop
LOOSE_KNEE_HIGH: Range = (2.4, 3.0)  # rad of bend, a loose knee's folded stop
HIP_MARGIN_TIGHT: Range = (0.3, 0.8)  # rad beyond the squat postures' hip angles, each side
HIP_MARGIN_LOOSE: Range = (1.0, 2.0)  # rad, the same for a loose hip
POSTURE_SAMPLES = 41  # leg lengths at which the stops are checked
RICH_SHARE = 0.35  # probability each field of the richer contract is set
THIGH_COM_SHARE: Range = (0.1, 0.6)  # thigh_com / thigh_length
CALF_COM_SHARE: Range = (0.3, 0.9)  # calf_com / calf_length
LINK_INERTIA_FACTOR: Range = (0.5, 2.0)  # link pitch inertia / (m l^2 / 12)
COM_OFFSET_X_SHARE: Range = (-0.25, 0.25)  # com_offset x / box x size
COM_OFFSET_Z_SHARE: Range = (0.5, 1.5)  # com_offset z / (box z size / 2)
MAX_REDRAWS = 1000  # draws refused in a row before the generator gives up (a bug, not a draw)


def body_pitch_inertia(spec: RobotSpec) -> float:
    """The body's pitch inertia about its CoM (kg m^2): the uniform box's ``m (sx² + sz²) / 12``."""
    sx, _, sz = spec.body.size
    return spec.body.mass * (sx * sx + sz * sz) / 12.0


def _uniform(rng: np.random.Generator, r: Range) -> float:
    return float(rng.uniform(r[0], r[1]))


def _log_uniform(rng: np.random.Generator, r: Range) -> float:
    return float(math.exp(rng.uniform(math.log(r[0]), math.log(r[1]))))


def _postures(spec: RobotSpec, lo: float, hi: float) -> list[kinematics.Posture]:
    """The squat postures (body upright, CoM over the axle) at leg lengths ``lo``..``hi`` (m)."""
    return [kinematics.inverse(spec, float(x)) for x in np.linspace(lo, hi, POSTURE_SAMPLES)]


def stops_allow(spec: RobotSpec) -> str | None:
    """None when the joint stops allow every squat posture from ``min_length`` to the
    longest leg the knee allows (body upright, CoM over the axle); else what they block."""
    lg = spec.leg
    top = leg_range.knee_allowed_longest(spec)
    if top - lg.min_length < 0.05:
        return f"the knee's stops leave {top - lg.min_length:.3f} m of squat (< 0.05 m)"
    knee_lo, knee_hi = lg.knee_stops
    hip = leg_range.model_hip_range(spec)
    for p in _postures(spec, lg.min_length, top):
        # (no stated knee stops: the legs run to straight, the model's stop within microns of it)
        if lg.knee_range is not None and not knee_lo - 1e-9 <= p.q_knee <= knee_hi + 1e-9:
            return f"the knee stop blocks the {p.length:.3f} m leg"
        if hip is not None and not hip[0] <= p.q_hip <= hip[1]:
            return f"the hip stop blocks the {p.length:.3f} m leg"
    return None


def _knee_range(rng: np.random.Generator, mode: str, l1: float, l2: float, min_length: float) -> Range | None:
    """The knee's stops (rad of bend) in ``mode``, for the drawn min_length (m)."""
    if mode == "none":
        return None
    if mode == "loose":
        return _uniform(rng, LOOSE_KNEE_LOW), _uniform(rng, LOOSE_KNEE_HIGH)
    reach = l1 + l2
    straightest = _uniform(rng, STRAIGHT_SHARE) * reach
    probe = RobotSpec(leg=Leg(thigh_length=l1, calf_length=l2, min_length=0.5 * reach))
    low = kinematics.knee_angle(probe, straightest)
    high = min(kinematics.knee_angle(probe, min_length) + _uniform(rng, KNEE_MARGIN), math.pi)
    return low, high


def _hip_range(rng: np.random.Generator, mode: str, spec: RobotSpec) -> Range | None:
    """The hip's stops (rad, in the spec's frame) in ``mode``, around the squat postures."""
    if mode == "none":
        return None
    margin = HIP_MARGIN_TIGHT if mode == "tight" else HIP_MARGIN_LOOSE
    q = [p.q_hip for p in _postures(spec, spec.leg.min_length, leg_range.knee_allowed_longest(spec))]
    lo, hi = min(q) - _uniform(rng, margin), max(q) + _uniform(rng, margin)
    return (lo, hi) if spec.leg.knee_direction == "forward" else (-hi, -lo)


def _maybe(rng: np.random.Generator, value: float) -> float | None:
    """``value`` with probability :data:`RICH_SHARE`, else None (the draw is made either way,
    so the stream does not depend on which fields are set)."""
    return value if rng.uniform() < RICH_SHARE else None


def _draw_once(rng: np.random.Generator) -> RobotSpec:
    """One draw (may raise :class:`InputError` or :class:`ValueError` when it is refused)."""
    total = _log_uniform(rng, TOTAL_MASS)
    body_mass = _uniform(rng, BODY_SHARE) * total
    k_lo, k_hi = GYRATION_RADIUS
    inertia_range = (
        max(BODY_PITCH_INERTIA[0], body_mass * k_lo**2),
        min(BODY_PITCH_INERTIA[1], body_mass * k_hi**2),
    )
    inertia = _log_uniform(rng, inertia_range)
    aspect = _log_uniform(rng, BODY_ASPECT)
    sx = math.sqrt(12.0 * inertia / body_mass / (1.0 + aspect * aspect))
    sz = aspect * sx
    side = 0.5 * (total - body_mass)  # kg per side: thigh, knee motor, calf, axle, wheel
    wheel_mass = _log_uniform(rng, (WHEEL_MASS[0], min(WHEEL_MASS[1], WHEEL_MASS_CAP * side)))
    thigh_mass, knee_motor_mass, calf_mass, axle_mass = (
        float(x) * (side - wheel_mass) for x in rng.dirichlet(LEG_MASS_SPLIT)
    )
    l1, l2 = _uniform(rng, LINK_LENGTH), _uniform(rng, LINK_LENGTH)
    reach = l1 + l2
    radius, width = _uniform(rng, WHEEL_RADIUS), _uniform(rng, WHEEL_WIDTH)
    hip_spacing = _uniform(rng, HIP_SPACING)
    sy = _uniform(rng, BODY_WIDTH_SHARE) * hip_spacing
    hip_torque, knee_torque = _log_uniform(rng, LEG_TORQUE), _log_uniform(rng, LEG_TORQUE)
    wheel_torque = _log_uniform(rng, WHEEL_TORQUE)
    direction = "forward" if rng.uniform() < 0.5 else "backward"
    hip_mode, knee_mode = (STOP_MODES[int(rng.integers(len(STOP_MODES)))] for _ in range(2))
    # the richer contract (every value drawn, each kept with probability RICH_SHARE)
    thigh_com = _maybe(rng, _uniform(rng, THIGH_COM_SHARE) * l1)
    calf_com = _maybe(rng, _uniform(rng, CALF_COM_SHARE) * l2)
    thigh_inertia = _maybe(rng, _uniform(rng, LINK_INERTIA_FACTOR) * thigh_mass * l1 * l1 / 12.0)
    calf_inertia = _maybe(rng, _uniform(rng, LINK_INERTIA_FACTOR) * calf_mass * l2 * l2 / 12.0)
    offset_x, offset_z = _uniform(rng, COM_OFFSET_X_SHARE) * sx, _uniform(rng, COM_OFFSET_Z_SHARE) * sz / 2
    com_offset = (offset_x, offset_z) if rng.uniform() < RICH_SHARE else None
    min_share = _uniform(rng, MIN_LENGTH_SHARE)

    # min_length: its share of the reach, raised to its floors
    hips_inside = 0.0 if com_offset is None else max(0.0, sz / 2 - com_offset[1])  # m of box below the hips
    min_length = max(
        min_share * reach, WHEEL_CLEARANCE * radius + hips_inside, LINK_FLOOR * abs(l1 - l2) + 1e-4
    )
    probe = RobotSpec(leg=Leg(thigh_length=l1, calf_length=l2, min_length=0.5 * reach))
    knee_range = _knee_range(rng, knee_mode, l1, l2, min_length)
    folded = (knee_range or KNEE_RANGE)[1]
    min_length = max(min_length, STOP_FLOOR * kinematics.leg_length(probe, folded))

    spec = RobotSpec(
        body=Body(mass=body_mass, size=(sx, sy, sz), com_offset=com_offset),
        leg=Leg(
            thigh_length=l1,
            calf_length=l2,
            thigh_mass=thigh_mass,
            calf_mass=calf_mass,
            knee_motor_mass=knee_motor_mass,
            hip_spacing=hip_spacing,
            min_length=min_length,
            thigh_com=thigh_com,
            thigh_inertia=thigh_inertia,
            calf_com=calf_com,
            calf_inertia=calf_inertia,
            knee_range=knee_range,
            knee_direction=direction,
        ),
        wheel=Wheel(radius=radius, width=width, mass=wheel_mass, axle_mass=axle_mass),
        actuators=Actuators(
            hip_torque_limit=hip_torque, knee_torque_limit=knee_torque, wheel_torque_limit=wheel_torque
        ),
    )
    hip_range = _hip_range(rng, hip_mode, spec)
    if hip_range is not None:
        spec = replace(spec, leg=replace(spec.leg, hip_range=hip_range))
    blocked = stops_allow(spec)
    if blocked is not None:
        raise ValueError(blocked)
    return robot_limits.check(spec)


@dataclass(frozen=True)
class Family:
    """Robots drawn from one seed, and the draws refused on the way.

    Attributes:
        robots: the valid robots, in order.
        redraws: per robot, the draws refused before it.
        reasons: why draws were refused (the first words of each message) and how often.
    """

    robots: tuple[RobotSpec, ...]
    redraws: tuple[int, ...]
    reasons: dict[str, int]


def _reason(e: Exception) -> str:
    """A refusal's message up to its first number, so like ones count together."""
    text = str(e).splitlines()[0] if str(e) else type(e).__name__
    return re.split(r"[(\d]", text, maxsplit=1)[0].rstrip(" -+(") or text


def draw_robot(seed: int, index: int) -> tuple[RobotSpec, list[str]]:
    """Robot ``index`` of the family of ``seed``, and the reasons of the draws refused first."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, index]))
    refused: list[str] = []
    for _ in range(MAX_REDRAWS):
        try:
            return _draw_once(rng), refused
        except (InputError, ValueError) as e:
            refused.append(_reason(e))
    raise RuntimeError(
        f"{MAX_REDRAWS} draws in a row refused for robot {index} of seed {seed}: {refused[-1]}"
    )


def draw_family(n: int, seed: int) -> Family:
    """``n`` valid robots of ``seed`` (see the module docstring), with the refused draws."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        raise ValueError(f"n must be an integer >= 0, got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    robots, redraws, reasons = [], [], Counter[str]()
    for i in range(n):
        spec, refused = draw_robot(seed, i)
        robots.append(spec)
        redraws.append(len(refused))
        reasons.update(refused)
    return Family(tuple(robots), tuple(redraws), dict(sorted(reasons.items())))


def generate(n: int, seed: int) -> list[RobotSpec]:
    """``n`` valid robots drawn from ``seed`` (the same seed, the same robots)."""
    return list(draw_family(n, seed).robots)


def describe(spec: RobotSpec) -> str:
    """One short line: mass, body share, body pitch inertia, links, wheel, torques, options."""
    lg, wh, act = spec.leg, spec.wheel, spec.actuators
    stops = [name for name, r in (("hip", lg.hip_range), ("knee", lg.knee_range)) if r is not None]
    rich = [
        name
        for name in ("thigh_com", "thigh_inertia", "calf_com", "calf_inertia")
        if getattr(lg, name) is not None
    ] + (["com_offset"] if spec.body.com_offset is not None else [])
    extras = f"{lg.knee_direction} knees" + (f", stops {'+'.join(stops)}" if stops else "")
    if rich:
        extras += f", {len(rich)} rich"
    return (
        f"{spec.total_mass:.1f} kg, body {100 * spec.body.mass / spec.total_mass:.0f} %, "
        f"I {body_pitch_inertia(spec):.3f} kg m², links {lg.thigh_length:.2f}/{lg.calf_length:.2f} m "
        f"(min {lg.min_length:.2f}), wheel {wh.radius:.3f} m {wh.mass:.2f} kg, "
        f"hip/knee/wheel {act.hip_torque_limit:.0f}/{act.knee_torque_limit:.0f}/"
        f"{act.wheel_torque_limit:.1f} N·m, {extras}"
    )
