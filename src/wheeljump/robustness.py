"""Robustness: does a plan still hit its height when the model is wrong?

A :class:`Perturbation` holds the ranges of the model errors, one named field
each; :func:`sample` draws one perturbed robot from them (a plant
:class:`~wheeljump.robot.RobotSpec` and a :class:`~wheeljump.sim.Disturbance`)
with an explicit numpy Generator. The controller and the plan keep the
*nominal* spec: they do not know the true robot (``sim.jump(spec, plan, cfg,
plant=..., disturbance=...)``). :func:`replay` jumps one plan on N perturbed
robots (in a process pool), :func:`summarize` turns the episodes' metrics
into the distribution reported by ``wheeljump robustness``.

**Ranges** are given at the reference scale ``REFERENCE_SCALE = 0.2`` (the
defaults below, as issue 8 asks) and scaled by ``--perturb SCALE``: a range of
kind *relative*, *added* or *absolute* is multiplied by ``SCALE / 0.2``; a
*factor* range (log-uniform) is raised to that power. SCALE 0 is the nominal
robot. Every range is ``(low, high)``, drawn uniformly (log-uniformly for the
factors), independently per robot.

**TOML** (``--perturbations FILE``): keys are the field names, values
``[low, high]`` or one number (a fixed value); fields left out keep the
defaults; the file's ranges are taken as given at the reference scale::

    knee_damping = [0.8, 1.25]   # factor
    motor_delay = [0.0, 0.001]   # s
    base_vz_noise = 0.0          # m/s std: no noise

**Sample streams**: robot ``i`` of seed ``s`` is drawn from
``numpy.random.default_rng((stream, s, i))``; the same (stream, seed, index)
gives the same robot whatever N is. ``wheeljump robustness`` uses stream
:data:`EVAL_STREAM`, robust BOTP :data:`TRAIN_STREAM`, so the robots a plan was
optimized on are not the ones it is judged on.
"""

from __future__ import annotations

import math
import os
import tomllib
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from wheeljump import metrics, pool, profiles, sim
from wheeljump.controller import ControllerConfig, JumpPlan
from wheeljump.errors import InputError
from wheeljump.files import read_text
from wheeljump.robot import RobotSpec
from wheeljump.sim import Disturbance

REFERENCE_SCALE = 0.2  # the scale the default (and TOML) ranges are given at
DEFAULT_SCALE = 0.2
DEFAULT_SAMPLES = 100
EVAL_STREAM = 0  # sample stream of robustness replays
TRAIN_STREAM = 1  # sample stream of robust BOTP's training robots
MISSED_ERROR = 1.0  # |height_error| counted for an episode with no finite error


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
            the issue's x[0.5, 2] cannot scale the default robot's zero friction; this is
            a 0.1 N·m reference x[0, 2] that scales to none at SCALE 0.
        torque_limit: relative change of the hip and knee torque limits, uniform (-0.1, 0).
        ground_friction: relative change of the wheel/floor friction, uniform (-0.3, 0.3).
        motor_delay: command delay (s) *added* to the spec's ``motor_delay`` in the plant's
            drives (clipped at 0; the controller keeps the spec's value), uniform (0, 0.002),
            rounded to whole physics steps (0, 1 or 2 at 1 kHz); around a nominal 2 ms,
            e.g. (-0.001, 0.001).
        pitch_rate_noise: std (rad/s) of white noise on the measured pitch rate, uniform
            (0, 0.02) per robot.
        base_vz_noise: std (m/s) of white noise on the measured body vertical speed (what
            the take-off cut reads), uniform (0, 0.005) per robot.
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
    base_vz_noise: tuple[float, float] = (0.0, 0.005)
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
    "base_vz_noise": ("absolute", "m/s", 0.0, 1.0),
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
    )
    ground = replace(g, friction=g.friction * rel("ground_friction"))
    delay = max(0.0, a.motor_delay + _draw(rng, "motor_delay", pert.motor_delay))
    pitch_noise = _draw(rng, "pitch_rate_noise", pert.pitch_rate_noise)
    vz_noise = _draw(rng, "base_vz_noise", pert.base_vz_noise)
    seed = int(rng.integers(2**31))
    lag = max(0.0, a.torque_time_constant + _draw(rng, "torque_time_constant", pert.torque_time_constant))
    actuators = replace(actuators, motor_delay=delay, torque_time_constant=lag)
    try:
        plant = replace(spec, body=body, leg=leg, wheel=wheel, actuators=actuators, ground=ground)
    except InputError as e:
        raise InputError(f"the perturbation ranges make an invalid robot: {e}") from None
    return plant, Disturbance(0, pitch_noise, vz_noise, seed)


def robots(
    spec: RobotSpec, pert: Perturbation, n: int, seed: int, stream: int = EVAL_STREAM
) -> list[tuple[RobotSpec, Disturbance]]:
    """Perturbed robots ``0 .. n-1`` of ``seed`` (robot ``i`` from ``default_rng((stream,
    seed, i))``: independent of ``n``)."""
    return [sample(spec, pert, np.random.default_rng((stream, seed, i))) for i in range(n)]


# ---------------------------------------------------------------- episodes
def failed_metrics(height: float, reason: str) -> metrics.JumpMetrics:
    """The metrics of an episode that could not be simulated (a missed jump)."""
    return metrics.JumpMetrics(height, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False, True, reason)


def episode(
    spec: RobotSpec,
    plan: JumpPlan,
    cfg: ControllerConfig,
    height: float,
    plant: RobotSpec,
    disturbance: Disturbance,
) -> metrics.JumpMetrics:
    """The nominal plan and controller on one perturbed robot; never raises on a bad run."""
    try:
        tr = sim.jump(spec, plan, cfg, plant=plant, disturbance=disturbance)
    except Exception as exc:  # noqa: BLE001 -- a broken simulation is a missed jump
        return failed_metrics(height, f"simulation error: {exc}")
    return metrics.jump_metrics(tr, height)


_JOB: dict[str, Any] = {}  # a pool worker's episode context (set once by _init_worker)


def _init_worker(spec, plan, cfg, height) -> None:
    _JOB.update(spec=spec, plan=plan, cfg=cfg, height=height)


def _worker_episode(robot: tuple[RobotSpec, Disturbance]) -> metrics.JumpMetrics:
    j = _JOB
    return episode(j["spec"], j["plan"], j["cfg"], j["height"], *robot)


def default_workers() -> int:
    """Processes for a replay: every core (``os.cpu_count()``)."""
    return max(1, os.cpu_count() or 1)


def replay(
    spec: RobotSpec,
    plan: JumpPlan,
    cfg: ControllerConfig,
    height: float,
    robot_list: Sequence[tuple[RobotSpec, Disturbance]],
    workers: int = 1,
    on_episode: Callable[[int], None] | None = None,
) -> list[metrics.JumpMetrics]:
    """Jump ``plan`` (made for ``spec``) on each robot of ``robot_list``; the metrics in order.

    ``workers`` > 1 runs the episodes in that many spawned processes; ``on_episode`` is
    called with the number of episodes done after each one.
    """
    pool.check_workers(workers)
    out: list[metrics.JumpMetrics] = []
    workers = min(workers, max(1, len(robot_list)))
    if workers == 1:
        for r in robot_list:
            out.append(episode(spec, plan, cfg, height, *r))
            if on_episode is not None:
                on_episode(len(out))
        return out
    # the workers ignore Ctrl-C: the parent's KeyboardInterrupt ends the pool
    for m in pool.imap(
        _worker_episode,
        [(r,) for r in robot_list],
        workers,
        initializer=_init_worker,
        initargs=(spec, plan, cfg, height),
    ):
        out.append(m)
        if on_episode is not None:
            on_episode(len(out))
    return out


# ---------------------------------------------------------------- the distribution
@dataclass(frozen=True)
class Summary:
    """The distribution of a plan's jumps over perturbed robots.

    ``|height_error|`` statistics are over all episodes (an episode without a finite
    error counts as :data:`MISSED_ERROR`); percentiles interpolate linearly (numpy's
    default). ``fall_rate`` is the fraction of episodes that did not land (fell,
    diverged, or never touched down); energies (J) are over the episodes that landed.
    """

    n: int
    median_abs_error: float
    p95_abs_error: float
    worst_abs_error: float
    mean_error: float  # signed: the bias
    std_error: float  # signed: the spread
    fall_rate: float
    energy_mean: float  # J
    energy_std: float  # J
    failures: dict[str, int]  # reason -> count

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def abs_errors(ms: Sequence[metrics.JumpMetrics]) -> np.ndarray:
    """|height_error| of each episode (:data:`MISSED_ERROR` where it is not finite)."""
    e = np.array([m.height_error for m in ms], dtype=float)
    return np.where(np.isfinite(e), np.abs(e), MISSED_ERROR)


def summarize(ms: Sequence[metrics.JumpMetrics]) -> Summary:
    """The :class:`Summary` of a list of episode metrics (pure)."""
    if not ms:
        raise ValueError("no episodes to summarize")
    a = abs_errors(ms)
    e = np.array([m.height_error for m in ms], dtype=float)
    e = e[np.isfinite(e)]
    energy = np.array([m.energy for m in ms if m.landed and math.isfinite(m.energy)])
    failures: dict[str, int] = {}
    for m in ms:
        if not m.landed:
            reason = m.failure or "not calm after touchdown"
            failures[reason] = failures.get(reason, 0) + 1
    nan = math.nan
    return Summary(
        n=len(ms),
        median_abs_error=float(np.median(a)),
        p95_abs_error=float(np.percentile(a, 95)),
        worst_abs_error=float(a.max()),
        mean_error=float(e.mean()) if e.size else nan,
        std_error=float(e.std()) if e.size else nan,
        fall_rate=sum(not m.landed for m in ms) / len(ms),
        energy_mean=float(energy.mean()) if energy.size else nan,
        energy_std=float(energy.std()) if energy.size else nan,
        failures=failures,
    )


# ---------------------------------------------------------------- one robustness run
@dataclass(frozen=True)
class Report:
    """A plan on the nominal robot and on N perturbed ones (what ``wheeljump robustness``
    prints)."""

    nominal: metrics.JumpMetrics  # the plan on the nominal robot
    summary: Summary  # over the perturbed robots
    episodes: tuple[metrics.JumpMetrics, ...]  # per perturbed robot, in sample order
    open_loop_cut: float | None  # s after push start, for an open-loop run (else None)

    def as_dict(self) -> dict[str, Any]:
        return {
            "nominal": self.nominal.as_dict(),
            "summary": self.summary.as_dict(),
            "open_loop_cut": self.open_loop_cut,
            "episodes": [
                {"height_error": m.height_error, "landed": m.landed, "energy": m.energy, "failure": m.failure}
                for m in self.episodes
            ],
        }


def open_loop_plan(
    spec: RobotSpec, plan: JumpPlan, cfg: ControllerConfig, height: float
) -> tuple[JumpPlan, float, metrics.JumpMetrics]:
    """The open-loop twin of ``plan``: its push cut at the nominal robot's cut time.

    Returns (the open-loop plan, that cut time in s after push start, the nominal metrics).
    """
    tr = sim.jump(spec, plan, cfg)
    t_cut = profiles.cut_time(plan.profile)
    if t_cut is None:
        raise InputError(
            f"the {getattr(plan.profile, 'name', 'plan')} push of this plan has no "
            f"take-off cut on the nominal robot, so no open-loop twin; use a "
            f"BOTP (sigmoid or spline) or velocity plan"
        )
    return (
        replace(plan, profile=profiles.open_loop(plan.profile, t_cut)),
        t_cut,
        metrics.jump_metrics(tr, height),
    )


def evaluate(
    spec: RobotSpec,
    plan: JumpPlan,
    cfg: ControllerConfig,
    height: float,
    pert: Perturbation,
    samples: int = DEFAULT_SAMPLES,
    seed: int = 0,
    workers: int = 1,
    open_loop: bool = False,
    on_episode: Callable[[int], None] | None = None,
) -> Report:
    """Jump ``plan`` on the nominal robot and on ``samples`` perturbed ones (seed ``seed``,
    :data:`EVAL_STREAM`); with ``open_loop``, the plan's push is cut at the nominal robot's
    cut time instead of on the measured body speed."""
    if isinstance(samples, bool) or not isinstance(samples, int) or not 1 <= samples <= 100_000:
        raise InputError(f"--samples must be an integer in [1, 100000], got {samples!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError(f"--seed must be a non-negative integer, got {seed!r}")
    robot_list = robots(spec, pert, samples, seed)
    cut = None
    if open_loop:
        plan, cut, nominal = open_loop_plan(spec, plan, cfg, height)
    else:
        nominal = metrics.jump_metrics(sim.jump(spec, plan, cfg), height)
    ms = replay(spec, plan, cfg, height, robot_list, workers, on_episode)
    return Report(nominal, summarize(ms), tuple(ms), cut)
