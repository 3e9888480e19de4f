"""BOTP of the landing: a soft landing (:class:`~wheeljump.laws.SoftLanding`) for a given take-off.

The take-off of the plan is kept; Optuna's GP sampler searches the landing leg length
(fractions of the leg stroke), the share of the fall speed the wheels' glide to it
matches, and the glide's longest duration (in fall times ``sqrt(max_length / g)``). The objective
is the landing's peak ground force in body weights plus ``SETTLE_WEIGHT`` per second of
settling; a trial is infeasible unless the robot landed upright with no wheel leaving the
ground again, its knees off their fold stop and its pitch within ``MAX_LANDING_PITCH``.

With ``robots`` (plant spec, disturbance pairs, e.g. ``botp.robots(spec,
Settings(robust_samples=K, ranges=drive_ranges()))``), a robust study: every trial also lands on those
robots (the same ones for every trial: common random numbers); its objective is the worst
over the nominal robot and them (what a landing is judged on there is its tail: the p95 peak
force over the perturbed robots), and it is infeasible unless the nominal landing is feasible
and every robot landed (upright, calm). The result's metrics stay the nominal robot's.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from wheeljump import leg_range, metrics, plans, sim
from wheeljump.plant import Disturbance
from wheeljump.pool import limit_threads
from wheeljump.robot import RobotSpec
from wheeljump.trajectory import LANDING, Trajectory

from ._policy import newton_speed, secant_step
from ._settings import KNEE_MARGIN, MAX_LANDING_PITCH, TOLERANCE
from ._storage import quiet_optuna

LANDING_TRIALS = 30  # trials of a landing study
LANDING_ROBUST_TRIALS = 45  # trials of a robust one (its worst over robots: a rougher objective)
SETTLE_WEIGHT = 1.0  # body weights per second of settling (touchdown -> landed)
LENGTH_RANGE = (0.3, 0.75)  # landing leg length, fractions of the leg stroke above min_length
MATCHING_RANGE = (0.0, 0.95)  # share of the fall speed the glide takes off the wheels (plans: <= 0.95)
RETRACT_RANGE = (0.15, 1.5)  # the glide's longest duration, in fall times sqrt(max_length / g)
WARM_START = {"length": 0.6, "matching": 0.5, "retract": 0.3}  # the first trial, in those units


@dataclass(frozen=True)
class LandingResult:
    """The best soft landing found for a take-off: its plan parameters, metrics and trials."""

    params: plans.BotpParams | None  # None: no feasible trial
    metrics: metrics.JumpMetrics | None
    n_trials: int
    history: list[dict[str, Any]]  # per trial: peak_bw, settle_s, feasible (and robots_landed)
    retimed: int = 0  # simulations of a take-off speed put back on the height (retime_takeoff)


def _units(spec: RobotSpec) -> tuple[float, float, float]:
    """(shortest leg m, leg stroke m, fall time s): what the searched values are shares of."""
    lo = leg_range.shortest_leg(spec)
    stroke = spec.max_length - lo
    return lo, stroke, math.sqrt(spec.max_length / spec.gravity)


def landing_params(spec: RobotSpec, p: plans.BotpParams, x: dict[str, float]) -> plans.BotpParams:
    """The take-off ``p`` with the soft landing of searched values ``x`` (see the module)."""
    lo, stroke, fall_time = _units(spec)
    return replace(
        p,
        landing_length=lo + x["length"] * stroke,
        landing={"matching": x["matching"], "retract_time": x["retract"] * fall_time},
    )


def landing_score(spec: RobotSpec, tr: Trajectory, m: metrics.JumpMetrics) -> tuple[float, float]:
    """(objective, feasibility: <= 0 feasible) of a landing (see the module docstring)."""
    if not m.landed:
        return math.inf, 1.0
    knees = tr.knee_angle[tr.phase == LANDING]
    fold = float(knees.max()) if knees.size else 0.0
    c_knee = fold - (spec.leg.knee_stops[1] - KNEE_MARGIN)
    c_pitch = metrics.landing_pitch(tr) - MAX_LANDING_PITCH
    c_bounce = 0.5 if m.landing_bounces else -0.5
    return m.landing_peak_force_bw + SETTLE_WEIGHT * m.settle_time, max(c_knee, c_pitch, c_bounce)


def landing_values(spec: RobotSpec, p: plans.BotpParams) -> dict[str, float]:
    """Inverse of :func:`landing_params`: the searched values of ``p``'s soft landing, each
    clipped to its search range."""
    lo, stroke, fall_time = _units(spec)
    x = {
        "length": (p.landing_length - lo) / stroke,
        "matching": p.landing["matching"],
        "retract": p.landing["retract_time"] / fall_time,
    }
    ranges = {"length": LENGTH_RANGE, "matching": MATCHING_RANGE, "retract": RETRACT_RANGE}
    return {k: min(max(v, ranges[k][0]), ranges[k][1]) for k, v in x.items()}


def takeoff_violation(height_error: float, bound: float) -> float:
    """How far (> 0: infeasible) a landing's jump misses its height beyond ``bound`` (the
    |height error| the take-off itself leaves, at least BOTP's tolerance)."""
    return abs(height_error) - bound


RETIME_STEPS = 6  # secant steps of retime_takeoff


@dataclass(frozen=True)
class Retimed:
    """What :func:`retime_takeoff` found: the plan (None if not within its tolerance), the
    metrics and trajectory of its last jump, and the simulations it took."""

    params: plans.BotpParams | None
    metrics: metrics.JumpMetrics
    trajectory: Trajectory
    sims: int


def retime_takeoff(
    spec: RobotSpec,
    height: float,
    q: plans.BotpParams,
    steps: int = RETIME_STEPS,
    tolerance: float = TOLERANCE,
) -> Retimed:
    """The plan ``q`` with its take-off put back on ``height``, landing included: Newton's
    step on ``h ~ v^2`` for the take-off speed and, with a nominal apex (the flight trims its
    tuck to it, so it, not the speed, sets the clearance), the apex target raised by the
    miss; then secants on the apex target (or on the speed, without one), ``steps`` at
    most, until within ``tolerance`` (BOTP's by default)."""

    def run(x: plans.BotpParams) -> tuple[metrics.JumpMetrics, Trajectory]:
        tr = sim.jump(spec, plans.botp_plan(spec, x))
        return metrics.jump_metrics(tr, height), tr

    m, tr = run(q)
    key = "flight_apex" if q.flight_apex is not None else "takeoff_speed"  # what secants move
    prev: tuple[float, float] | None = None  # (its value, the error) of the last step
    for k in range(1, steps + 1):
        e = m.height_error
        if abs(e) <= tolerance:
            return Retimed(q, m, tr, k)
        x = float(getattr(q, key))
        if prev is None:  # Newton: the speed for the height, the target raised by the miss
            speed = newton_speed(q.takeoff_speed, e)
            q = replace(
                q, takeoff_speed=speed, flight_apex=None if key == "takeoff_speed" else x - e * height
            )
        else:
            if (e - prev[1]) * (x - prev[0]) <= 0.0:
                return Retimed(None, m, tr, k)  # no rising secant: the height does not follow
            new = secant_step(x, e, prev)
            q = replace(q, flight_apex=new) if key == "flight_apex" else replace(q, takeoff_speed=new)
        prev = (x, e)
        m, tr = run(q)
    return Retimed(None, m, tr, steps + 1)  # its last jump is not judged (the steps are used up)


def robot_score(m: metrics.JumpMetrics) -> float:
    """The objective of a landing on a perturbed robot of a robust study (its only constraint
    is that it landed: what the robots are judged on, ``bench/soft_landing.py``)."""
    if not m.landed:
        return math.inf
    return m.landing_peak_force_bw + SETTLE_WEIGHT * m.settle_time


def optimize_landing(
    spec: RobotSpec,
    height: float,
    p: plans.BotpParams,
    trials: int | None = None,
    seed: int = 0,
    robots: Sequence[tuple[RobotSpec, Disturbance]] = (),
    start: plans.BotpParams | None = None,
    takeoffs: Sequence[tuple[float, plans.BotpParams]] = (),
) -> LandingResult:
    """The soft landing of least peak force for the take-off of ``p`` at ``height`` (m);
    with ``robots``, of least worst score over the nominal robot and them, landing on all.
    ``trials`` defaults to ``LANDING_TRIALS``, with ``robots`` to ``LANDING_ROBUST_TRIALS``:
    on the default robot at 0.4 m with 2 ms of delay, the robust study's best of 30 trials
    (a 0.248 m leg, 4.98 body weights nominal) landed 96.8 % of 500 real-drive robots; its
    45 trials find the 0.35 m leg of 4.1.
    With ``start`` (a plan with a soft landing, e.g. a neighbouring height's), its landing
    is the first trial (continuation), then the usual warm start. With ``takeoffs``
    ((height m, plan) pairs, e.g. a library's take-offs between its grid heights), every
    trial also lands from each of them: the objective is the worst of the nominal
    landing's and theirs, feasible only if every one is (the metrics stay ``p``'s).

    A landing must leave the take-off as it is: a trial whose jump misses ``height`` by
    more than BOTP's ``TOLERANCE`` (or than ``p``'s own jump, if that misses by more) is
    infeasible. With no feasible landing, a nominal study's best landing that lands but
    moves the height gets its take-off speed put back on the height (:func:`retime_takeoff`;
    the result's ``retimed`` counts those simulations). A glide that starts before the
    wheels' apex (the flight declares the apex on the body's speed after its tuck, which a
    fast tuck of heavy legs makes early) lowers the clearance: on TITA at 0.208 m, a 3.0
    body-weight landing cost 1.9 % (tests/test_soft_landing.py). (Waiting for the wheels'
    apex instead lets BOTP's take-off tuck deeper, which its soft landing then cannot land
    softly from: default robot at 0.2 m, 4.8 body weights, not 2.9.)"""
    import optuna

    limit_threads()
    quiet_optuna(optuna)
    sampler = optuna.samplers.GPSampler(seed=seed, deterministic_objective=True, n_startup_trials=4)
    study = optuna.create_study(direction="minimize", sampler=sampler)
    if start is not None and start.landing:
        study.enqueue_trial(landing_values(spec, start))
    study.enqueue_trial(WARM_START)
    history: list[dict[str, Any]] = []
    best: tuple[float, plans.BotpParams, metrics.JumpMetrics] | None = None
    moved: tuple[float, plans.BotpParams] | None = None  # the best that only moves the height
    own = metrics.jump_metrics(sim.jump(spec, plans.botp_plan(spec, p)), height)
    takeoff_bound = max(abs(own.height_error), TOLERANCE)  # |height error| a landing may leave
    if trials is None:
        trials = LANDING_ROBUST_TRIALS if robots else LANDING_TRIALS
    for _ in range(trials):
        trial = study.ask()
        x = {
            "length": trial.suggest_float("length", *LENGTH_RANGE),
            "matching": trial.suggest_float("matching", *MATCHING_RANGE),
            "retract": trial.suggest_float("retract", *RETRACT_RANGE),
        }
        q = landing_params(spec, p, x)
        plan = plans.botp_plan(spec, q)
        tr = sim.jump(spec, plan)
        m = metrics.jump_metrics(tr, height)
        value, feasibility = landing_score(spec, tr, m)
        moves = takeoff_violation(m.height_error, takeoff_bound)
        if feasibility <= 0.0 < moves and (moved is None or value < moved[0]):
            moved = (value, q)
        feasibility = max(feasibility, moves)
        for h_other, p_other in takeoffs:
            tr_o = sim.jump(spec, plans.botp_plan(spec, landing_params(spec, p_other, x)))
            value_o, feasibility_o = landing_score(spec, tr_o, metrics.jump_metrics(tr_o, h_other))
            value, feasibility = max(value, value_o), max(feasibility, feasibility_o)
        entry: dict[str, Any] = {"peak_bw": m.landing_peak_force_bw, "settle_time": m.settle_time}
        if robots:
            values, landed = [value], 0
            for plant, dist in robots:
                tr_r = sim.jump(spec, plan, plant=plant, disturbance=dist)
                m_r = metrics.jump_metrics(tr_r, height)
                values.append(robot_score(m_r))
                feasibility = max(feasibility, -0.5 if m_r.landed else 1.0)
                landed += bool(m_r.landed)
            value = float(np.max(values))
            entry["robots_landed"] = landed
        trial.set_constraint("feasibility", feasibility)
        study.tell(trial, value if math.isfinite(value) else 100.0)
        feasible = feasibility <= 0.0
        history.append(entry | {"feasible": feasible})
        if feasible and (best is None or value < best[0]):
            best = (value, q, m)
    if best is None and moved is not None and not robots and not takeoffs:
        # Every soft landing moves the height (TITA: the glide starts at the flight's apex,
        # while the heavy legs still lift the wheels): the best of them, its take-off speed
        # put back on the height, if it still lands as softly.
        retimed = retime_takeoff(spec, height, moved[1])
        if retimed.params is not None:
            value, feasibility = landing_score(spec, retimed.trajectory, retimed.metrics)
            if feasibility <= 0.0:
                return LandingResult(retimed.params, retimed.metrics, trials, history, retimed.sims)
    if best is None:
        return LandingResult(None, None, trials, history)
    return LandingResult(best[1], best[2], trials, history)
