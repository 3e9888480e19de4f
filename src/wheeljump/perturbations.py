"""Perturbed robots: the ranges of the model errors and seeded draws from them.

A :class:`Perturbation` holds the ranges of the model errors, one named field
each; :func:`sample` draws one perturbed robot from them (a plant
:class:`~wheeljump.robot.RobotSpec` and a :class:`~wheeljump.plant.Disturbance`)
with an explicit numpy Generator; :func:`robots` draws N of them.

**Ranges** are given at the reference scale ``REFERENCE_SCALE = 0.2`` (the
defaults below) and scaled by ``--perturb SCALE``: a range of
kind *relative*, *added* or *absolute* is multiplied by ``SCALE / 0.2``; a
*factor* range (log-uniform) is raised to that power. SCALE 0 is the nominal
robot. Every range is ``(low, high)``, drawn uniformly (log-uniformly for the
factors), independently per robot.

**TOML** (``--perturbations FILE``): keys are the field names, values
``[low, high]`` or one number (a fixed value); fields left out keep the
defaults; the file's ranges are taken as given at the reference scale::

    knee_damping = [0.8, 1.25]   # factor
    motor_delay = [0.0, 0.001]   # s
    accelerometer_noise = 0.0    # m/s^2 std: no noise

**Sample streams**: robot ``i`` of seed ``s`` is drawn from
``numpy.random.default_rng((stream, s, i))``; the same (stream, seed, index)
gives the same robot whatever N is. ``wheeljump robustness`` uses stream
:data:`EVAL_STREAM`, robust BOTP :data:`TRAIN_STREAM`, so the robots a plan was
optimized on are not the ones it is judged on.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from wheeljump.errors import InputError
from wheeljump.files import read_text
from wheeljump.plant import Disturbance
from wheeljump.robot import RobotSpec

REFERENCE_SCALE = 0.2  # the scale the default (and TOML) ranges are given at
DEFAULT_SCALE = 0.2
EVAL_STREAM = 0  # sample stream of robustness replays
TRAIN_STREAM = 1  # sample stream of robust BOTP's training robots


@dataclass(frozen=True)
class Perturbation:
    """Ranges ``(low, high)`` of the model errors at the reference scale (0.2), SI.

    Attributes:
        body_mass: relative change of the body (trunk) mass, uniform (-0.2, 0.2).
        leg_mass: relative change of each leg mass (thigh, calf, knee motor, wheel,
            axle), drawn independently per mass, uniform (-0.2, 0.2); both legs alike.
        link_length: relative change of the thigh and of the calf length,
            independently, uniform (-0.02, 0.02).
        knee_damping: factor on the knee's viscous damping, log-uniform (0.5, 2).
        joint_friction: dry friction (N·m) *added* on hips and knees, uniform (0, 0.2):
            a factor x[0.5, 2] cannot scale the default robot's zero friction; this is
            a 0.1 N·m reference x[0, 2] that scales to none at SCALE 0.
        torque_limit: relative change of the hip and knee torque limits, uniform (-0.1, 0);
            their peak torques (``Actuators.<group>_peak_torque``), when given, scale alike.
        ground_friction: relative change of the wheel/floor friction, uniform (-0.3, 0.3).
        motor_delay: command delay (s) *added* to the spec's ``motor_delay`` in the plant's
            drives (clipped at 0; the controller keeps the spec's value), uniform (0, 0.002),
            rounded to whole physics steps (0, 1 or 2 at 1 kHz); around a nominal 2 ms,
            e.g. (-0.001, 0.001).
        pitch_rate_noise: std (rad/s) of white noise on the measured pitch rate, uniform
            (0, 0.02) per robot.
        accelerometer_noise: std (m/s^2) of white noise on each axis of the IMU's
            accelerometer (what the body's vertical speed and the ground force are estimated
            from), uniform (0, 0.04) per robot: up to a consumer MEMS IMU's (0.038 m/s^2 at
            175 µg/√Hz over a 500 Hz band).
        torque_time_constant: torque lag (s) *added* to the spec's ``torque_time_constant``
            in the plant's drives (clipped at 0), uniform (0, 0): none by default (drawn
            last, so the other draws of a seed do not depend on it).
    """

    body_mass: tuple[float, float] = (-0.20, 0.20)
    leg_mass: tuple[float, float] = (-0.20, 0.20)
    link_length: tuple[float, float] = (-0.02, 0.02)
    knee_damping: tuple[float, float] = (0.5, 2.0)
    joint_friction: tuple[float, float] = (0.0, 0.2)
    torque_limit: tuple[float, float] = (-0.10, 0.0)
    ground_friction: tuple[float, float] = (-0.30, 0.30)
    motor_delay: tuple[float, float] = (0.0, 0.002)
    pitch_rate_noise: tuple[float, float] = (0.0, 0.02)
    accelerometer_noise: tuple[float, float] = (0.0, 0.04)
    torque_time_constant: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        for f in fields(self):
            _check_range(f.name, getattr(self, f.name))

    def scaled(self, scale: float) -> Perturbation:
        """These ranges at ``scale`` (they are given at :data:`REFERENCE_SCALE`)."""
        scale = check_scale(scale)
        k = scale / REFERENCE_SCALE
        out = {}
        for f in fields(self):
            lo, hi = getattr(self, f.name)
            if KINDS[f.name][0] == "factor":
                out[f.name] = (lo**k, hi**k)
            else:
                out[f.name] = (lo * k, hi * k)
        try:
            return Perturbation(**out)
        except InputError as e:
            raise InputError(f"--perturb {scale:g} scales the ranges too far: {e}") from None

    def as_dict(self) -> dict[str, list[float]]:
        return {k: list(v) for k, v in asdict(self).items()}


# field -> (kind, unit, valid low, valid high): kinds decide how a range scales and is drawn
KINDS: dict[str, tuple[str, str, float, float]] = {
    "body_mass": ("relative", "", -0.9, 10.0),
    "leg_mass": ("relative", "", -0.9, 10.0),
    "link_length": ("relative", "", -0.2, 0.2),
    "knee_damping": ("factor", "", 1e-3, 1e3),
    "joint_friction": ("added", "N·m", 0.0, 10.0),
    "torque_limit": ("relative", "", -0.9, 1.0),
    "ground_friction": ("relative", "", -0.9, 5.0),
    "motor_delay": ("added", "s", -0.05, 0.05),
    "pitch_rate_noise": ("absolute", "rad/s", 0.0, 10.0),
    "accelerometer_noise": ("absolute", "m/s^2", 0.0, 10.0),
    "torque_time_constant": ("added", "s", -0.05, 0.05),
}


def _check_range(name: str, value: Any) -> tuple[float, float]:
    kind, unit, vlo, vhi = KINDS[name]
    what = f"perturbation {name} ({kind}{', ' + unit if unit else ''})"
    if not (
        isinstance(value, tuple | list)
        and len(value) == 2
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    ):
        raise InputError(f"{what} must be [low, high] or one number, got {value!r}")
    lo, hi = float(value[0]), float(value[1])
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise InputError(f"{what} must be finite, got [{lo:g}, {hi:g}]")
    if lo > hi:
        raise InputError(f"{what} must have low <= high, got [{lo:g}, {hi:g}]")
    if lo < vlo or hi > vhi:
        raise InputError(f"{what} must lie within [{vlo:g}, {vhi:g}], got [{lo:g}, {hi:g}]")
    return lo, hi


def check_scale(scale: Any) -> float:
    if (
        isinstance(scale, bool)
        or not isinstance(scale, int | float)
        or not (math.isfinite(scale) and 0.0 <= scale <= 1.0)
    ):
        raise InputError(f"--perturb must be a scale in [0, 1] (0.2: the default ranges), got {scale!r}")
    return float(scale)


def from_dict(data: dict[str, Any]) -> Perturbation:
    """Ranges from a dict (keys: field names; left-out fields keep the defaults)."""
    if not isinstance(data, dict):
        raise InputError("perturbations must be a table of field = [low, high]")
    valid = [f.name for f in fields(Perturbation)]
    kwargs = {}
    for key, value in data.items():
        if key not in valid:
            raise InputError(f"unknown perturbation {key!r}; valid: {', '.join(valid)}")
        if isinstance(value, int | float) and not isinstance(value, bool):
            value = [value, value]
        kwargs[key] = _check_range(key, value)
    return Perturbation(**kwargs)


def load(path: str | Path) -> Perturbation:
    """Ranges from a TOML file (one-line :class:`InputError` on any problem)."""
    p = Path(path)
    try:
        data = tomllib.loads(read_text(p, "perturbations file"))
    except UnicodeDecodeError:
        raise InputError(f"perturbations file {p} is not valid TOML: not UTF-8 text") from None
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"perturbations file {p} is not valid TOML: {e}") from None
    try:
        return from_dict(data)
    except InputError as e:
        raise InputError(f"{p}: {e}") from None


# ---------------------------------------------------------------- sampling
def _draw(rng: np.random.Generator, name: str, r: tuple[float, float]) -> float:
    lo, hi = r
    if KINDS[name][0] == "factor":
        return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
    return float(rng.uniform(lo, hi))


def sample(spec: RobotSpec, pert: Perturbation, rng: np.random.Generator) -> tuple[RobotSpec, Disturbance]:
    """One perturbed robot: (the plant's spec, with its drives' delay and lag; its sensor noise).

    The draws happen in a fixed order, so the same generator state gives the same robot.

    Raises:
        InputError: the ranges make an invalid robot (e.g. links too short to squat).
    """

    def rel(name: str) -> float:
        return 1.0 + _draw(rng, name, getattr(pert, name))

    b, lg, wh, a, g = spec.body, spec.leg, spec.wheel, spec.actuators, spec.ground
    body = replace(b, mass=b.mass * rel("body_mass"))
    thigh_mass, calf_mass, motor_mass = (
        m * rel("leg_mass") for m in (lg.thigh_mass, lg.calf_mass, lg.knee_motor_mass)
    )
    wheel_mass, axle_mass = wh.mass * rel("leg_mass"), wh.axle_mass * rel("leg_mass")
    thigh, calf = lg.thigh_length * rel("link_length"), lg.calf_length * rel("link_length")
    leg = replace(
        lg,
        thigh_mass=thigh_mass,
        calf_mass=calf_mass,
        knee_motor_mass=motor_mass,
        thigh_length=thigh,
        calf_length=calf,
    )
    wheel = replace(wh, mass=wheel_mass, axle_mass=axle_mass)
    damping = a.knee_damping * _draw(rng, "knee_damping", pert.knee_damping)
    friction = a.joint_friction + _draw(rng, "joint_friction", pert.joint_friction)
    torque = rel("torque_limit")
    actuators = replace(
        a,
        knee_damping=damping,
        joint_friction=friction,
        hip_torque_limit=a.hip_torque_limit * torque,
        knee_torque_limit=a.knee_torque_limit * torque,
        # a weaker motor is weaker at its peak too (the torque-speed curve scales with it)
        hip_peak_torque=None if a.hip_peak_torque is None else a.hip_peak_torque * torque,
        knee_peak_torque=None if a.knee_peak_torque is None else a.knee_peak_torque * torque,
    )
    ground = replace(g, friction=g.friction * rel("ground_friction"))
    delay = max(0.0, a.motor_delay + _draw(rng, "motor_delay", pert.motor_delay))
    pitch_noise = _draw(rng, "pitch_rate_noise", pert.pitch_rate_noise)
    accel_noise = _draw(rng, "accelerometer_noise", pert.accelerometer_noise)
    seed = int(rng.integers(2**31))
    lag = max(0.0, a.torque_time_constant + _draw(rng, "torque_time_constant", pert.torque_time_constant))
    actuators = replace(actuators, motor_delay=delay, torque_time_constant=lag)
    try:
        plant = replace(spec, body=body, leg=leg, wheel=wheel, actuators=actuators, ground=ground)
    except InputError as e:
        raise InputError(f"the perturbation ranges make an invalid robot: {e}") from None
    return plant, Disturbance(0, pitch_noise, accel_noise, seed)


DRIVE_DELAY_SPREAD = 0.001  # s: real drives' delay within this of the one the spec says
DRIVE_MAX_LAG = 0.004  # s: and a torque lag up to this the spec does not know of


def drive_ranges(
    delay_spread: float = DRIVE_DELAY_SPREAD, max_lag: float = DRIVE_MAX_LAG
) -> tuple[tuple[str, float, float], ...]:
    """Real drives as ``(name, low, high)`` ranges, used as given (``botp.Settings.ranges``):
    the plant's delay within ``delay_spread`` s of the spec's, a lag in ``[0, max_lag]`` s."""
    return (("motor_delay", -delay_spread, delay_spread), ("torque_time_constant", 0.0, max_lag))


def robots(
    spec: RobotSpec, pert: Perturbation, n: int, seed: int, stream: int = EVAL_STREAM
) -> list[tuple[RobotSpec, Disturbance]]:
    """Perturbed robots ``0 .. n-1`` of ``seed`` (robot ``i`` from ``default_rng((stream,
    seed, i))``: independent of ``n``)."""
    return [sample(spec, pert, np.random.default_rng((stream, seed, i))) for i in range(n)]
