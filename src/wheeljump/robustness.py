"""Robustness: does a plan still hit its height when the model is wrong?

The perturbed robots come from :mod:`wheeljump.perturbations` (re-exported here).
The controller and the plan keep the *nominal* spec: they do not know the true robot
(``sim.jump(spec, plan, plant=..., disturbance=...)``). :func:`replay` jumps one plan
on N perturbed robots (in a process pool), :func:`summarize` turns the episodes'
metrics into the distribution reported by ``wheeljump robustness``, and
:func:`evaluate` does both for a plan, optionally with its open-loop twin.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from wheeljump import metrics, pool, profiles, sim
from wheeljump.controller import JumpPlan
from wheeljump.errors import InputError
from wheeljump.metrics import failed_metrics
from wheeljump.perturbations import (
    DEFAULT_SCALE,
    DRIVE_DELAY_SPREAD,
    DRIVE_MAX_LAG,
    EVAL_STREAM,
    KINDS,
    REFERENCE_SCALE,
    TRAIN_STREAM,
    Perturbation,
    check_scale,
    drive_ranges,
    from_dict,
    load,
    robots,
    sample,
)
from wheeljump.plant import Disturbance
from wheeljump.robot import RobotSpec

DEFAULT_SAMPLES = 100
MISSED_ERROR = 1.0  # |height_error| counted for an episode with no finite error


# ---------------------------------------------------------------- episodes
def episode(
    spec: RobotSpec,
    plan: JumpPlan,
    height: float,
    plant: RobotSpec,
    disturbance: Disturbance,
) -> metrics.JumpMetrics:
    """The nominal plan and controller on one perturbed robot; never raises on a bad run."""
    try:
        tr = sim.jump(spec, plan, plant=plant, disturbance=disturbance)
    except Exception as exc:  # noqa: BLE001 -- a broken simulation is a missed jump
        return failed_metrics(height, f"simulation error: {exc}")
    return metrics.jump_metrics(tr, height)


_JOB: dict[str, Any] = {}  # a pool worker's episode context (set once by _init_worker)


def _init_worker(spec: RobotSpec, plan: JumpPlan, height: float) -> None:
    _JOB.update(spec=spec, plan=plan, height=height)


def _worker_episode(robot: tuple[RobotSpec, Disturbance]) -> metrics.JumpMetrics:
    j = _JOB
    return episode(j["spec"], j["plan"], j["height"], *robot)


def default_workers() -> int:
    """Processes for a replay: every core (``os.cpu_count()``)."""
    return max(1, os.cpu_count() or 1)


def replay(
    spec: RobotSpec,
    plan: JumpPlan,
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
            out.append(episode(spec, plan, height, *r))
            if on_episode is not None:
                on_episode(len(out))
        return out
    # the workers ignore Ctrl-C: the parent's KeyboardInterrupt ends the pool
    for m in pool.imap(
        _worker_episode,
        [(r,) for r in robot_list],
        workers,
        initializer=_init_worker,
        initargs=(spec, plan, height),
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
    worst_torque_step: float  # N·m per ms, the knee command's largest step, push to
    # touchdown (metrics.JumpMetrics.max_torque_step), over the episodes that landed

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
    steps = [m.max_torque_step for m in ms if m.landed and math.isfinite(m.max_torque_step)]
    failures: dict[str, int] = {}
    for m in ms:
        if not m.landed:
            reason = m.failure or "not calm after touchdown"
            if reason.startswith(metrics.HOP_FAILURE):  # one kind, whatever each hop's size
                reason = metrics.HOP_FAILURE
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
        worst_torque_step=max(steps, default=math.nan),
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
    spec: RobotSpec, plan: JumpPlan, height: float
) -> tuple[JumpPlan, float, metrics.JumpMetrics]:
    """The open-loop twin of ``plan``: its push cut at the nominal robot's cut time.

    Returns (the open-loop plan, that cut time in s after push start, the nominal metrics).
    """
    tr = sim.jump(spec, plan)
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
        plan, cut, nominal = open_loop_plan(spec, plan, height)
    else:
        nominal = metrics.jump_metrics(sim.jump(spec, plan), height)
    ms = replay(spec, plan, height, robot_list, workers, on_episode)
    return Report(nominal, summarize(ms), tuple(ms), cut)


__all__ = [
    "DEFAULT_SAMPLES",
    "DEFAULT_SCALE",
    "DRIVE_DELAY_SPREAD",
    "DRIVE_MAX_LAG",
    "EVAL_STREAM",
    "KINDS",
    "MISSED_ERROR",
    "REFERENCE_SCALE",
    "TRAIN_STREAM",
    "Perturbation",
    "Report",
    "Summary",
    "abs_errors",
    "check_scale",
    "default_workers",
    "drive_ranges",
    "episode",
    "evaluate",
    "failed_metrics",
    "from_dict",
    "load",
    "open_loop_plan",
    "replay",
    "robots",
    "sample",
    "summarize",
]
