"""One BOTP evaluation: simulate a plan, score it, check its constraints; the trial objective."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from wheeljump import metrics, perturbations, plans, sim
from wheeljump.metrics import JumpMetrics
from wheeljump.robot import RobotSpec

from ._settings import (
    CONSTRAINTS,
    ENERGY_WEIGHT,
    KNEE_MARGIN,
    LANDING_ROBUST_SAMPLES,
    MAX_LANDING_PITCH,
    MAX_TORQUE_STEP,
    RECONTACT_FORCE_SCALE,
    Settings,
)
from ._space import search_space, to_params


@dataclass(frozen=True)
class Evaluation:
    """One simulated trial: its metrics, objective value and constraint values."""

    params: plans.BotpParams
    metrics: JumpMetrics
    objective: float
    constraints: tuple[float, ...]  # named by CONSTRAINTS
    landing_pitch: float  # rad, max |pitch| after touchdown
    samples: tuple[JumpMetrics, ...] = ()  # per robot, for a robust evaluation

    @property
    def feasible(self) -> bool:
        return all(c <= 0.0 for c in self.constraints)


def objective_value(
    m: metrics.JumpMetrics, spec: RobotSpec, height: float, energy_weight: float = ENERGY_WEIGHT
) -> float:
    """``e^2 + w E / (M g h)`` (see the package docstring)."""
    e = m.height_error if math.isfinite(m.height_error) else -1.0
    energy = m.energy if math.isfinite(m.energy) else 0.0
    return e * e + energy_weight * energy / (spec.total_mass * spec.gravity * height)


def evaluate(
    spec: RobotSpec,
    height: float,
    p: plans.BotpParams,
    energy_weight: float = ENERGY_WEIGHT,
    robots: Sequence[tuple[RobotSpec, sim.Disturbance]] = (),
) -> Evaluation:
    """Simulate the jump of ``p`` and score it; never raises on a bad simulation.

    The returned params carry the nominal jump's predicted wheel apex (``flight_apex``, unless ``p``
    has one): replayed, the plan's flight trims its tuck to it on another robot; and its push's
    momentum per unit of body speed (``cut_share``): replayed, the push cuts on the momentum;
    and its push's body speed per unit of the leg's rate (``push_rate_ratio``): replayed, the
    flight measures the robot's links against it.

    With ``robots`` (plant spec, disturbance) pairs, the robust evaluation: the plan
    (made for ``spec``, with the nominal jump's apex) on each robot; the objective is the
    mean, each constraint the worst over the robots, the metrics the means
    (:func:`mean_metrics`).
    """
    nominal = _evaluate_one(spec, height, p, energy_weight)
    if not robots:
        return nominal
    p = nominal.params  # with the nominal jump's apex: the robots' flights trim to it
    evs = [_evaluate_one(spec, height, p, energy_weight, plant, dist) for plant, dist in robots]
    c_step, c_land, c_knee, c_contact = (max(ev.constraints[i] for ev in evs) for i in range(4))
    worst = (c_step, c_land, c_knee, c_contact)  # the worst over the robots, per constraint
    return Evaluation(
        p,
        mean_metrics([ev.metrics for ev in evs]),
        float(np.mean([ev.objective for ev in evs])),
        worst,
        max(ev.landing_pitch for ev in evs),
        tuple(ev.metrics for ev in evs),
    )


def unmeasured(p: plans.BotpParams, apex: bool = False) -> plans.BotpParams:
    """``p`` without what its nominal jump measures (:func:`evaluate` records them again):
    the push's momentum share and rate ratio and, with ``apex``, the flight's apex targets."""
    p = replace(p, cut_share=None, push_rate_ratio=None)
    return replace(p, flight_apex=None, apex_drift=None) if apex else p


def mean_metrics(ms: Sequence[metrics.JumpMetrics]) -> metrics.JumpMetrics:
    """One summary of several robots' jumps: means of the heights, errors, energies,
    speeds and times; maxima of the torques, steps, forces and re-contacts; landed if all landed."""

    def mean(key: str) -> float:
        return float(np.mean([getattr(m, key) for m in ms]))

    def most(key: str) -> float:
        return float(max(getattr(m, key) for m in ms))

    failure = next((m.failure for m in ms if m.failure), None)
    means = ("wheel_clearance", "height_error", "energy", "pushoff_energy", "takeoff_speed", "flight_time")
    maxima = (
        "peak_knee_torque",
        "max_torque_step",
        "landing_torque_step",
        "landing_peak_force",
        "recontact_peak_force",
        "liftoff_push_torque",
    )
    fields: dict[str, Any] = {k: mean(k) for k in means} | {k: most(k) for k in maxima}
    return replace(
        ms[0],
        **fields,
        recontacts=max(m.recontacts for m in ms),
        landed=all(m.landed for m in ms),
        fell=any(m.fell for m in ms),
        failure=failure,
    )


def robust_summary(samples: Sequence[metrics.JumpMetrics]) -> dict[str, Any]:
    """What a robust trial keeps of its K robots: signed errors, their mean and RMS."""
    e = [m.height_error for m in samples]
    return {
        "samples": len(e),
        "errors": e,
        "mean_error": float(np.mean(e)),
        "rms_error": float(np.sqrt(np.mean(np.square(e)))),
        "landed": sum(m.landed for m in samples),
    }


def _evaluate_one(
    spec: RobotSpec,
    height: float,
    p: plans.BotpParams,
    energy_weight: float,
    plant: RobotSpec | None = None,
    disturbance: sim.Disturbance = sim.Disturbance(),
) -> Evaluation:
    try:
        tr = sim.jump(spec, plans.botp_plan(spec, p), plant=plant, disturbance=disturbance)
    except Exception as exc:  # noqa: BLE001 -- a broken simulation is a failed trial
        m = metrics.failed_metrics(height, f"simulation error: {exc}")
        failed = (1.0,) * len(CONSTRAINTS)  # every constraint violated
        return Evaluation(p, m, objective_value(m, spec, height, energy_weight), failed, math.inf)
    if plant is None and p.flight_apex is None and tr.predicted_apex is not None:
        # what a robot's flight trims to, at the brake's end and later on
        drift = tuple((t, a - tr.predicted_apex) for t, a in tr.apex_track) or None
        p = replace(p, flight_apex=tr.predicted_apex, apex_drift=drift)
    if plant is None and p.cut_share is None and tr.cut_share is not None:
        p = replace(p, cut_share=tr.cut_share)  # a robot's push cuts on the CoM's speed by it
    if plant is None and p.push_rate_ratio is None and tr.push_rate_ratio is not None:
        p = replace(p, push_rate_ratio=tr.push_rate_ratio)  # a robot's flight measures its links by it
    m = metrics.jump_metrics(tr, height)
    landing_pitch = metrics.landing_pitch(tr)
    c_land = (landing_pitch - MAX_LANDING_PITCH) if m.landed else 1.0
    knee = metrics.least_knee_angle(tr)
    c_knee = (spec.leg.knee_stops[0] + KNEE_MARGIN) - knee if knee is not None else 0.0
    c_step = m.max_torque_step - MAX_TORQUE_STEP
    c_contact = recontact_constraint(m)
    return Evaluation(
        p,
        m,
        objective_value(m, spec, height, energy_weight),
        (c_step, min(c_land, 1.0), c_knee, c_contact),
        landing_pitch,
    )


def recontact_constraint(m: JumpMetrics) -> float:
    """A clean take-off: -0.1 without a re-contact, else 0.1 + the re-contact's peak force in
    units of ``RECONTACT_FORCE_SCALE`` (a harder strike is more infeasible)."""
    if m.recontacts == 0:
        return -0.1
    return 0.1 + m.recontact_peak_force / RECONTACT_FORCE_SCALE


def robots(spec: RobotSpec, settings: Settings) -> list[tuple[RobotSpec, sim.Disturbance]]:
    """The K perturbed robots of a robust study (``settings.robust_samples``, drawn from
    ``settings.perturbation()`` on the training stream with ``settings.seed``); none for a
    nominal study."""
    if settings.robust_samples <= 0:
        return []
    return perturbations.robots(
        spec, settings.perturbation(), settings.robust_samples, settings.seed, perturbations.TRAIN_STREAM
    )


def landing_robots(spec: RobotSpec, settings: Settings) -> list[tuple[RobotSpec, sim.Disturbance]]:
    """The perturbed robots of a robust study's landing: at least ``LANDING_ROBUST_SAMPLES``
    (the take-off's K first), none for a nominal study."""
    if settings.robust_samples <= 0:
        return []
    return robots(
        spec, replace(settings, robust_samples=max(settings.robust_samples, LANDING_ROBUST_SAMPLES))
    )


class Objective:
    """The trial objective of one study: suggest, simulate, store the result in the trial."""

    def __init__(self, spec: RobotSpec, height: float, settings: Settings) -> None:
        self.spec, self.height, self.settings = spec, height, settings
        self.space = search_space(spec, settings.profile, settings.narrowed, settings.robust_samples > 0)
        self.robots = robots(spec, settings)  # the same K robots for every trial
        self.sim_seconds = 0.0

    def __call__(self, trial) -> float:
        x = {k: trial.suggest_float(k, lo, hi) for k, (lo, hi) in self.space.items()}
        t0 = time.perf_counter()
        p = to_params(self.spec, self.height, self.settings.profile, x)
        ev = evaluate(self.spec, self.height, p, self.settings.energy_weight, self.robots)
        self.sim_seconds += time.perf_counter() - t0
        result = {
            "params": ev.params.as_dict(),
            "metrics": ev.metrics.as_dict(),
            "constraints": dict(zip(CONSTRAINTS, ev.constraints, strict=True)),
            "landing_pitch": ev.landing_pitch if math.isfinite(ev.landing_pitch) else None,
        }
        if ev.samples:
            result["robust"] = robust_summary(ev.samples)
        trial.set_user_attr("result", result)
        trial.set_constraint("feasibility", max(ev.constraints))
        return ev.objective
