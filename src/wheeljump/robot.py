"""RobotSpec: the wheeled-bipedal robot, in SI units, validated, read from and written to TOML.

The default is the paper's 7.8 kg robot (Zhuang et al., ICARM 2021; see
``shared/reference/original.md``): a 5 kg box body, two serial two-link legs
(hip pitch, knee) of 0.22 m links, and 1 kg wheels of 0.05 m radius.

Mass placement (as the original Webots model): each thigh's mass is lumped at
its hip, each knee motor at its knee, each calf's mass and the wheel's force
sensor (``axle_mass``) at the axle, and the wheel is a uniform disc.

TOML layout (a contract; keys left out take the default robot's values)::

    [body]      mass, size
    [leg]       thigh_length, calf_length, thigh_mass, calf_mass, knee_motor_mass,
                hip_spacing, min_length
    [wheel]     radius, width, mass, axle_mass
    [actuators] hip_torque_limit, knee_torque_limit, wheel_torque_limit, joint_speed_limit,
                hip_damping, knee_damping, wheel_damping, joint_friction,
                motor_delay, torque_time_constant
    [ground]    friction
    [sim]       timestep

Optional keys of the richer contract (left out: the model above, unchanged; written
only when set)::

    [body]      com_offset = [x, z]          body CoM from the hip axis, m
                imu_position = [x, z]        the IMU from the body's CoM (body frame), m
    [leg]       thigh_com, calf_com           link CoM along the link, m (from hip, knee)
                thigh_inertia, calf_inertia   pitch inertia about that CoM, kg m^2
                hip_range, knee_range         stops, rad ([low, high]; knee: of bend)
                knee_direction                "forward" or "backward"
                thigh_envelope, calf_envelope the link's collision envelope: [[along, forward,
                                              radius], ...], m (see :class:`Leg`)
    [wheel]     inertia                       spin inertia, kg m^2
    [actuators] hip_armature, knee_armature, wheel_armature   rotor inertia, kg m^2
                <group>_peak_torque           N·m, >= <group>_torque_limit
                <group>_derate_speed          rad/s, where the torque starts to fall
                <group>_no_load_speed         rad/s, where it reaches zero (inf: never)
                (group: hip, knee, wheel; see :class:`TorqueSpeed`)
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import tomli_w

from wheeljump.errors import InputError
from wheeljump.files import read_text
from wheeljump.spec_checks import (
    ENVELOPES,
    HASH_OPTIONAL,
    OPTIONAL,
    PAIRS,
    check_number,
    check_optional,
    validate,
)

INF = math.inf

# Fixed by the model built from every spec (not TOML fields):
KNEE_RANGE = (0.02, 2.95)  # rad, mechanical stops: just short of straight .. fully folded
POINT_RADIUS = 0.012  # m, radius of the spheres that carry lumped masses (inertia only)
GROUPS = ("hip", "knee", "wheel")  # the joint groups; each has its drives' torque-speed curve


@dataclass(frozen=True)
class Body:
    """The base (trunk): a uniform box, CoM at its centre; the hips sit at its bottom face."""

    mass: float = 5.0  # kg
    size: tuple[float, float, float] = (0.15, 0.10, 0.23)  # m, [x (forward), y (lateral), z]
    # m, [x, z] of the body's CoM relative to the hip axis (midway between the hips); None:
    # [0, size z / 2] (the hips at the bottom face, under the CoM)
    com_offset: tuple[float, float] | None = None
    # m, [x, z] of the IMU (its accelerometer) from the body's CoM in the body frame (x
    # forward, z up); None: at the CoM
    imu_position: tuple[float, float] | None = None


@dataclass(frozen=True)
class Leg:
    """One serial two-link leg (both legs are equal)."""

    thigh_length: float = 0.22  # m, hip to knee
    calf_length: float = 0.22  # m, knee to wheel axle
    thigh_mass: float = 0.1  # kg, lumped at the hip
    calf_mass: float = 0.1  # kg, lumped at the axle
    knee_motor_mass: float = 0.1  # kg, at the knee
    hip_spacing: float = 0.25  # m, lateral distance between the two hips
    min_length: float = 0.10  # m, shortest collision-free hip-to-axle distance
    # Optional (None: as above). Link CoMs (m, from the proximal joint along the link) and
    # pitch inertias about them (kg m^2): thigh_mass at thigh_com, calf_mass at calf_com.
    thigh_com: float | None = None  # m from the hip; None: 0 (at the hip)
    thigh_inertia: float | None = None  # kg m^2 about its CoM; None: a point mass
    calf_com: float | None = None  # m from the knee; None: calf_length (at the axle)
    calf_inertia: float | None = None  # kg m^2 about its CoM; None: a point mass
    hip_range: tuple[float, float] | None = None  # rad, hip stops about +y; None: no stops
    knee_range: tuple[float, float] | None = None  # rad of bend (> 0 bent); None: KNEE_RANGE
    # "forward" or "backward": the way the knees bend. The sagittal dynamics are mirror-equal,
    # so a backward-knee robot is modelled as its mirror image (knees forward, body CoM offset
    # and hip range mirrored in x); its "forward" is then the world's -x.
    knee_direction: str = "forward"
    # The collision envelope of the parts of each link that can reach the floor (the wheel's
    # excepted): points [along, forward, radius] (m) in the link's sagittal plane, ``along``
    # from the link's proximal joint (hip, knee) towards its distal one (knee, axle),
    # ``forward`` across it, positive to the robot's front when the link hangs straight down;
    # each point is a sphere of ``radius`` (>= 0). A box gives its corners with radius 0, a
    # sphere its centre and radius, a capsule its two ends and radius, a mesh its hull's
    # vertices. Empty: the link never reaches the floor.
    thigh_envelope: tuple[tuple[float, float, float], ...] = ()
    calf_envelope: tuple[tuple[float, float, float], ...] = ()

    @property
    def knee_stops(self) -> tuple[float, float]:
        """The knee's mechanical stops (rad of bend): ``knee_range``, else :data:`KNEE_RANGE`."""
        return KNEE_RANGE if self.knee_range is None else self.knee_range


@dataclass(frozen=True)
class Wheel:
    """A wheel: a uniform disc on the axle at the end of the calf."""

    radius: float = 0.05  # m
    width: float = 0.03  # m
    mass: float = 1.0  # kg, the rotating disc
    axle_mass: float = 0.1  # kg, non-rotating mass at the axle (the original's force sensor)
    inertia: float | None = None  # kg m^2 about the axle; None: a uniform disc (mass radius^2 / 2)


@dataclass(frozen=True)
class TorqueSpeed:
    """A joint group's torque-speed curve: the torque its drive produces in the direction of
    motion is ``peak_torque`` up to ``derate_speed``, then falls linearly to zero at
    ``no_load_speed`` (``inf``: never); against the motion (braking) the peak is there at any
    speed. The default robot's curve is flat at its torque limit.
    """

    peak_torque: float  # N·m
    derate_speed: float = 0.0  # rad/s
    no_load_speed: float = INF  # rad/s

    def available(self, speed: float) -> float:
        """The torque (N·m, >= 0) available in the direction of a joint speed ``speed`` (rad/s)."""
        w = abs(speed)
        if w <= self.derate_speed:
            return self.peak_torque
        slope_share = (w - self.derate_speed) / (self.no_load_speed - self.derate_speed)
        return self.peak_torque * max(0.0, 1.0 - slope_share)


@dataclass(frozen=True)
class Actuators:
    """Six joints, each with its servo drive; limits are the drives' (N·m, rad/s).

    A drive receives a command (position, velocity, feed-forward torque, kp, kd) from
    the controller ``motor_delay`` s after it was sent (the bus and the host loop),
    runs the PD loop itself on the joint's current state, and produces the torque with
    a first-order lag of ``torque_time_constant`` s. Both are 0 on the paper's robot.
    """

    hip_torque_limit: float = 35.0  # N·m
    knee_torque_limit: float = 35.0  # N·m
    wheel_torque_limit: float = 5.0  # N·m
    joint_speed_limit: float = INF  # rad/s; torque derated linearly to zero at this speed
    hip_damping: float = 0.0  # N·m·s/rad
    knee_damping: float = 0.1  # N·m·s/rad
    wheel_damping: float = 0.0  # N·m·s/rad
    joint_friction: float = 0.0  # N·m, dry (Coulomb) friction on hips and knees
    motor_delay: float = 0.0  # s, controller command -> drive (rounded to whole physics steps)
    torque_time_constant: float = 0.0  # s, first-order lag of the produced torque
    # Rotor inertia reflected at the joint (MuJoCo armature), kg m^2
    hip_armature: float = 0.0
    knee_armature: float = 0.0
    wheel_armature: float = 0.0
    # Torque-speed curves (N·m, rad/s; None: see above)
    hip_peak_torque: float | None = None
    hip_derate_speed: float | None = None
    hip_no_load_speed: float | None = None
    knee_peak_torque: float | None = None
    knee_derate_speed: float | None = None
    knee_no_load_speed: float | None = None
    wheel_peak_torque: float | None = None
    wheel_derate_speed: float | None = None
    wheel_no_load_speed: float | None = None

    def torque_speed(self, group: str) -> TorqueSpeed:
        """The torque-speed curve of ``group`` (one of :data:`GROUPS`), left-out keys filled in."""
        if group not in GROUPS:
            raise ValueError(f"group must be one of {', '.join(GROUPS)}, got {group!r}")
        peak = getattr(self, f"{group}_peak_torque")
        derate = getattr(self, f"{group}_derate_speed")
        no_load = getattr(self, f"{group}_no_load_speed")
        if no_load is None:
            no_load = INF if group == "wheel" else self.joint_speed_limit
        return TorqueSpeed(
            getattr(self, f"{group}_torque_limit") if peak is None else peak,
            0.0 if derate is None else derate,
            no_load,
        )


@dataclass(frozen=True)
class Ground:
    friction: float = 1.0  # Coulomb friction coefficient wheel/floor


@dataclass(frozen=True)
class Sim:
    timestep: float = 0.001  # s, physics step = control period


@dataclass(frozen=True)
class RobotSpec:
    """The whole robot. Frozen: derive a variant with :func:`dataclasses.replace`."""

    body: Body = field(default_factory=Body)
    leg: Leg = field(default_factory=Leg)
    wheel: Wheel = field(default_factory=Wheel)
    actuators: Actuators = field(default_factory=Actuators)
    ground: Ground = field(default_factory=Ground)
    sim: Sim = field(default_factory=Sim)
    gravity: float = 9.81  # m/s^2

    def __post_init__(self) -> None:
        validate(self)

    # --- derived masses (kg) -------------------------------------------------
    @property
    def total_mass(self) -> float:
        """M: everything."""
        return self.lifted_mass + 2 * (self.wheel.mass + self.wheel.axle_mass)

    @property
    def lifted_mass(self) -> float:
        """m_b of the paper: what the knees lift (body, thighs, calves, knee motors)."""
        lg = self.leg
        return self.body.mass + 2 * (lg.thigh_mass + lg.calf_mass + lg.knee_motor_mass)

    @property
    def max_length(self) -> float:
        """Longest hip-to-axle distance (straight leg), m."""
        return self.leg.thigh_length + self.leg.calf_length

    @property
    def delay_steps(self) -> int:
        """The drives' command delay in whole physics steps: round(motor_delay / timestep)."""
        return int(round(self.actuators.motor_delay / self.sim.timestep))

    @property
    def hip_height_above_body_com(self) -> float:
        """Hips sit at the body's bottom face: this is minus half the body height (m), or
        minus the z of ``[body] com_offset`` when given."""
        if self.body.com_offset is not None:
            return -self.body.com_offset[1]
        return -0.5 * self.body.size[2]

    def hash(self) -> str:
        """A short stable hash of every field: studies, plans and libraries carry it."""
        d = to_dict(self)
        act = d["actuators"]
        for key, default in HASH_OPTIONAL.items():
            if act[key] == default:
                del act[key]
        text = json.dumps(d, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:12]


_SECTIONS: dict[str, type] = {
    "body": Body,
    "leg": Leg,
    "wheel": Wheel,
    "actuators": Actuators,
    "ground": Ground,
    "sim": Sim,
}


def _rich_defaults(section: str) -> dict[str, Any]:
    cls = _SECTIONS[section]
    return {f.name: f.default for f in fields(cls) if f.name in OPTIONAL.get(section, ())}


def to_dict(spec: RobotSpec) -> dict[str, Any]:
    """Plain nested dict (TOML/JSON-ready; an infinite speed limit is written as ``inf``).

    The richer contract's fields are left out while at their default."""
    out: dict[str, Any] = {}
    for section in _SECTIONS:
        d = dataclasses.asdict(getattr(spec, section))
        for key, default in _rich_defaults(section).items():
            if d[key] == default:
                del d[key]
            elif key in PAIRS:
                d[key] = list(d[key])
            elif key in ENVELOPES:
                d[key] = [list(point) for point in d[key]]
        if "size" in d:
            d["size"] = list(d["size"])
        out[section] = d
    out["robot"] = {"gravity": spec.gravity}
    return out


def from_dict(data: dict[str, Any]) -> RobotSpec:
    """Build a spec from a nested dict; missing keys take the default robot's values."""
    if not isinstance(data, dict):
        raise InputError("robot spec must be a table of sections")
    parts: dict[str, Any] = {}
    gravity = 9.81
    for section, content in data.items():
        if section == "robot":
            if not isinstance(content, dict) or set(content) - {"gravity"}:
                raise InputError("[robot] accepts only: gravity")
            gravity = content.get("gravity", gravity)
            continue
        if section not in _SECTIONS:
            raise InputError(f"unknown section [{section}]; valid sections: {', '.join(_SECTIONS)}, robot")
        if not isinstance(content, dict):
            raise InputError(f"[{section}] must be a table")
        cls = _SECTIONS[section]
        valid = [f.name for f in fields(cls)]
        for key in content:
            if key not in valid:
                raise InputError(f"unknown key [{section}] {key}; valid keys: {', '.join(valid)}")
        kwargs = dict(content)
        for key, value in kwargs.items():
            if key in OPTIONAL.get(section, ()):
                kwargs[key] = check_optional(section, key, value)
            elif key == "size":
                if not isinstance(value, list) or len(value) != 3:
                    raise InputError(f"[body] size must be [x, y, z] in m, got {value!r}")
                kwargs[key] = tuple(value)
            else:
                check_number(section, key, value)
        parts[section] = cls(**kwargs)
    check_number("robot", "gravity", gravity)
    return RobotSpec(**parts, gravity=float(gravity))


def load(path: str | Path) -> RobotSpec:
    """Read a robot spec from a TOML file (one-line :class:`InputError` on any problem)."""
    p = Path(path)
    try:
        text = read_text(p, "robot file")
    except UnicodeDecodeError:
        raise InputError(
            f"robot file {p} is not valid TOML: not UTF-8 text (a robot file "
            f"is TOML; see `wheeljump robot export --toml`)"
        ) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"robot file {p} is not valid TOML: {e}") from None
    return from_dict(data)


def dumps(spec: RobotSpec) -> str:
    """TOML text of the spec (infinite values are written as TOML ``inf``)."""
    return tomli_w.dumps(to_dict(spec))


def resolve(path: str | Path | None) -> RobotSpec:
    """The spec in ``path``, or the default robot when ``path`` is None."""
    return RobotSpec() if path is None else load(path)


DEFAULT_ROBOT = RobotSpec()  # the paper's robot: ControllerConfig's and BalanceConfig's gains are its
