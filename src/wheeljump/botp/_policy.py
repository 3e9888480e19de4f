"""What BOTP reads from a study's trials: the answer, the height polish, progress, the early
stop, and why a study that finds nothing fails."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Any

from wheeljump import metrics

from ._settings import MIN_IMPROVEMENT, SPEED_BAND, TOLERANCE, TRIALS_TOLERANCE, Settings


def trial_result(trial) -> dict[str, Any]:
    """What the objective stored in a finished trial: params, metrics, constraints."""
    return trial.user_attrs["result"]


def is_feasible(trial) -> bool:
    """Whether a finished trial met every constraint (False without a stored result)."""
    r = trial.user_attrs.get("result")
    return r is not None and all(c <= 0.0 for c in r["constraints"].values())


def finished_trials(trials) -> list:
    """The COMPLETE trials of ``trials``, by trial number."""
    from optuna.trial import TrialState

    return sorted((t for t in trials if t.state == TrialState.COMPLETE), key=lambda t: t.number)


def least_objective(trials):
    """The feasible finished trial of least objective (None if there is none)."""
    ok = [t for t in finished_trials(trials) if is_feasible(t)]
    return min(ok, key=lambda t: (t.value, t.number)) if ok else None


def best_trial(trials, tolerance: float = TOLERANCE):
    """The answer: the feasible finished trial of least objective among those within
    ``tolerance`` of the height, else among all feasible ones (None if there is none)."""
    ok = [t for t in finished_trials(trials) if is_feasible(t)]
    close = [t for t in ok if abs(trial_result(t)["metrics"]["height_error"]) <= tolerance]
    pool = close or ok
    return min(pool, key=lambda t: (t.value, t.number)) if pool else None


PROMISING_ERROR = 0.1  # |height error| within which an off-height trial may be polished


def on_height_objective(trial) -> float:
    """The objective ``trial`` would have on the height: its energy term (objective minus
    the squared error) scaled to the height (energy roughly proportional to it)."""
    e = trial_result(trial)["metrics"]["height_error"]
    return (trial.value - e * e) / (1.0 + e)


def promising(trial, least) -> bool:
    """Whether the off-height ``trial`` is worth a height polish though it is not the least
    objective: within :data:`PROMISING_ERROR` of the height, and on the height it would
    beat the least objective ``least`` (a trial) by ``MIN_IMPROVEMENT``. The GP finds
    low-energy plans a few per cent off the height that the squared error hides."""
    e = trial_result(trial)["metrics"]["height_error"]
    if least is None or abs(e) > PROMISING_ERROR:
        return False
    return on_height_objective(trial) < least.value * (1.0 - MIN_IMPROVEMENT)


def newton_speed(speed: float, error: float) -> float:
    """The take-off speed (m/s) for the height from ``speed``, whose jump misses it by the
    relative ``error``: Newton's step on the ballistic scaling ``h ~ v^2``."""
    return speed * (1.0 + error) ** -0.5


def secant_step(x: float, error: float, prev: tuple[float, float] | list[float]) -> float:
    """The secant through (``x``, ``error``) and ``prev`` = (x, error) to zero error, within
    10 % of ``x`` (the caller checks that the secant rises)."""
    new = x - error * (x - prev[0]) / (error - prev[1])
    return min(max(new, 0.9 * x), 1.1 * x)


def polish_step(trial, tolerance: float) -> dict[str, float] | None:
    """The height-polish trial for finished ``trial`` (see the package docstring), or None.

    The first step is Newton's on the ballistic scaling ``h ~ v^2``; from a polished
    trial, the secant through it and the trial it was polished from.
    """
    e = trial_result(trial)["metrics"]["height_error"]
    if abs(e) <= tolerance / 2 or e <= -0.5:
        return None
    x = dict(trial.params)
    key = "speed_ratio" if "speed_ratio" in x else "takeoff_speed"
    v = x[key] + (1.0 if key == "speed_ratio" else 0.0)  # the take-off speed, up to a factor
    new = newton_speed(v, e)
    prev = trial.user_attrs.get("polish_from")  # (v, e) of the trial this one was polished from
    if prev is not None and (e - prev[1]) * (v - prev[0]) > 0.0:  # a rising secant
        new = secant_step(v, e, prev)
    x[key] = new - (1.0 if key == "speed_ratio" else 0.0)
    if key == "speed_ratio":
        x[key] = min(max(x[key], -SPEED_BAND), SPEED_BAND)
    return x


def polish_origin(trial) -> list[float]:
    """(v, e) of ``trial`` as :func:`polish_step` reads it from the next trial."""
    x = trial.params
    v = x["speed_ratio"] + 1.0 if "speed_ratio" in x else x["takeoff_speed"]
    return [v, trial_result(trial)["metrics"]["height_error"]]


@dataclass
class Progress:
    """What a progress bar shows after each finished trial."""

    done: int
    budget: int
    best_error: float | None  # signed relative height error of the best trial
    best_energy: float | None  # J


def progress_of(trials, budget: int) -> Progress:
    """Finished trials and the current answer's error and energy."""
    done = finished_trials(trials)
    best = best_trial(trials)
    if best is None:
        return Progress(len(done), budget, None, None)
    m = trial_result(best)["metrics"]
    return Progress(len(done), budget, m["height_error"], m["energy"])


def should_stop(trials, settings: Settings) -> bool:
    """The documented early stop (package docstring); False when ``patience`` is 0."""
    if settings.patience <= 0:
        return False
    done = finished_trials(trials)
    best = best_trial(trials, settings.tolerance)
    if best is None or abs(trial_result(best)["metrics"]["height_error"]) > settings.tolerance:
        return False
    least = least_objective(trials)
    if least.value < best.value * (1.0 - MIN_IMPROVEMENT):  # a better plan still off height
        return False
    best_j, since = math.inf, 0
    for t in done:
        if is_feasible(t) and t.value < best_j * (1.0 - MIN_IMPROVEMENT):
            best_j, since = t.value, 0
        else:
            since += 1
    return since >= settings.patience


def summarize(trials) -> tuple[int | None, int | None, list[dict[str, Any]]]:
    """(trial_of_best, trials_to_tolerance, history) over the finished trials, 1-based."""
    done = finished_trials(trials)
    best = best_trial(trials)
    of_best = next((i + 1 for i, t in enumerate(done) if best and t.number == best.number), None)
    to_tol = next(
        (
            i + 1
            for i, t in enumerate(done)
            if abs(trial_result(t)["metrics"]["height_error"]) <= TRIALS_TOLERANCE and is_feasible(t)
        ),
        None,
    )
    history = [
        {
            "trial": i + 1,
            "objective": t.value,
            **{k: trial_result(t)["metrics"][k] for k in ("height_error", "energy", "landed")},
            "feasible": is_feasible(t),
            "params": trial_result(t)["params"],
        }
        for i, t in enumerate(done)
    ]
    return of_best, to_tol, history


FIRST_TRIALS = 20  # a study none of whose first this many trials is feasible stops
FAILURE_ATTR = "failure"  # user attribute of a trial whose objective raised: its one-line error
# A failed jump's metrics.failure, then the constraints in this order, name why a trial is no answer
JUMP_FAILURES = ("fell", "no lift-off", "no touchdown")
CONSTRAINT_ORDER = ("landing", "recontact", "knee_range", "torque_step")
# What to change, by failure kind
FAILURE_HINTS = {
    "raised": "the search cannot run this robot; check its file with `wheeljump robot show` "
    "and report the error with it",
    "simulation error": "MuJoCo cannot simulate this robot; check its masses and inertias "
    "(`wheeljump robot show`)",
    "diverged": "the simulation diverges; lower [sim] timestep or check the masses, inertias "
    "and torque limits",
    "fell": "the robot falls; try a lower --height (see the reachable range in "
    "`wheeljump robot show`) or more wheel torque ([actuators] wheel_torque_limit)",
    "no lift-off": "the knees do not lift the robot off; raise [actuators] knee_torque_limit "
    "or try a lower --height",
    "no touchdown": "the wheels do not land within the episode; try a lower --height",
    "landing": "the landings fall or pitch too far; try a lower --height or more wheel torque "
    "([actuators] wheel_torque_limit)",
    "recontact": "the wheels strike the ground again after lift-off; try a lower --height",
    "knee_range": "the legs reach the knee's straight stop; try a lower --height, or give the "
    "real stop as [leg] knee_range",
    "torque_step": "the knee torque steps beyond the slew limit; try --profile spline or a lower --height",
    "hop": "the wheels leave the ground in the squat (the robot shakes on its contacts); check the "
    "balance with `wheeljump robot check`, or try a shallower squat (a lower --height)",
}


def failure_of(trial) -> tuple[str, str] | None:
    """Why a finished or failed trial is no answer, as (kind, detail): a key of
    :data:`FAILURE_HINTS` and what the trial recorded; None for a feasible trial or a
    failed one that did not raise (its worker died: it is retried)."""
    from optuna.trial import TrialState

    if trial.state == TrialState.FAIL:
        error = trial.user_attrs.get(FAILURE_ATTR)
        return None if error is None else ("raised", error)
    r = trial.user_attrs.get("result")
    if r is None or is_feasible(trial):
        return None
    failure = r["metrics"].get("failure")
    if failure in JUMP_FAILURES:
        return failure, f"the jump {failure}" if failure == "fell" else failure
    if failure and failure.startswith(metrics.HOP_FAILURE):
        return "hop", failure
    if failure:
        return ("simulation error" if failure.startswith("simulation error") else "diverged"), failure
    c = r["constraints"]  # a study older than a constraint has no value for it
    name = next((n for n in CONSTRAINT_ORDER if c.get(n, 0.0) > 0.0), "landing")
    return name, f"the {name} constraint ({c.get(name, 0.0):+.3g})"


def failed_start(trials, first: int = FIRST_TRIALS) -> str | None:
    """One line when none of the study's first ``first`` trials (finished, or failed by
    raising) is feasible: the most common failure, an example, and what to change; None
    while fewer have run or once one of them is feasible."""
    from optuna.trial import TrialState

    ran = sorted(
        (t for t in trials if t.state in (TrialState.COMPLETE, TrialState.FAIL)), key=lambda t: t.number
    )
    failures = []
    for t in ran:
        f = failure_of(t)
        if f is None and t.state == TrialState.COMPLETE:
            return None  # a feasible trial
        if f is not None:
            failures.append(f)
        if len(failures) == first:
            break
    if len(failures) < first:
        return None
    kind, n = Counter(k for k, _ in failures).most_common(1)[0]
    detail = next(d for k, d in failures if k == kind)
    return (
        f"none of its first {first} trials is feasible; most often ({n} of {first}): {detail}; "
        + FAILURE_HINTS[kind]
    )
