"""The landing: each BOTP plan landing hard and soft against the constant-force bound, its
figure and its table.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from wheeljump import botp, metrics, plans, sim
from wheeljump.robot import RobotSpec
from wheeljump.trajectory import LANDING, Trajectory

LANDING_HEIGHTS = (0.20, 0.30, 0.40, 0.50)  # m, the heights of the landing figure and table
LANDING_TRIALS = botp.LANDING_TRIALS  # trials of each soft landing study (the CLI's default)
LANDING_SEED = 0  # of the soft landing studies
LANDING_FIGURE = "fig_landing_force.png"


def landing_stroke_room(spec: RobotSpec, p: plans.BotpParams) -> float:
    """D (m): the plan's landing leg length minus the lowest safe leg length, the stroke a
    landing can stop the body in."""
    return p.landing_length - spec.leg.min_length


def force_bound_bw(height: float, stroke: float) -> float:
    """The least constant leg force (body weights) that stops a body fallen ``height`` m
    within ``stroke`` m: ``M g (h + D) = F D``, so ``F / (M g) = 1 + h / D``."""
    return 1.0 + height / stroke


@dataclass(frozen=True)
class Landing:
    """One height's BOTP take-off landing as planned (hard) and with a soft landing."""

    height: float  # m, desired clearance (the h of the bound)
    hard: metrics.JumpMetrics
    hard_stroke: float  # m, D of the hard plan (:func:`landing_stroke_room`)
    soft: metrics.JumpMetrics | None  # None: no feasible soft landing in the trials
    soft_stroke: float | None  # m, D of the soft plan
    trials: int  # of the soft landing study
    soft_params: plans.BotpParams | None = None

    @property
    def hard_bound_bw(self) -> float:
        return force_bound_bw(self.height, self.hard_stroke)

    @property
    def soft_bound_bw(self) -> float | None:
        return None if self.soft_stroke is None else force_bound_bw(self.height, self.soft_stroke)

    def as_dict(self) -> dict[str, Any]:
        return {
            "height": self.height,
            "hard": self.hard.as_dict(),
            "hard_stroke": self.hard_stroke,
            "hard_bound_bw": self.hard_bound_bw,
            "soft": None if self.soft is None else self.soft.as_dict(),
            "soft_stroke": self.soft_stroke,
            "soft_bound_bw": self.soft_bound_bw,
            "soft_params": None if self.soft_params is None else self.soft_params.as_dict(),
            "trials": self.trials,
        }


def landing_case(
    spec: RobotSpec,
    height: float,
    p: plans.BotpParams,
    hard: Trajectory,
    trials: int = LANDING_TRIALS,
    seed: int = LANDING_SEED,
) -> tuple[Landing, dict[str, Trajectory]]:
    """The hard landing ``hard`` (the trajectory of ``botp_plan(spec, p)``) of the take-off
    ``p`` at ``height`` (m) against its soft landing (``botp.optimize_landing``, ``trials``,
    ``seed``): the :class:`Landing` and the trajectories by name (``hard``, ``soft``)."""
    lr = botp.optimize_landing(spec, height, p, trials, seed=seed)
    trs = {"hard": hard}
    soft_stroke = None
    if lr.params is not None:
        trs["soft"] = sim.jump(spec, plans.botp_plan(spec, lr.params))
        soft_stroke = landing_stroke_room(spec, lr.params)
    row = Landing(
        height,
        metrics.jump_metrics(hard, height),
        landing_stroke_room(spec, p),
        lr.metrics,
        soft_stroke,
        lr.n_trials,
        lr.params,
    )
    return row, trs


def landing_force_bw(tr: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """(time from touchdown in ms, both wheels' vertical ground force in body weights) from
    the touchdown sample (the row read at the ``touchdown`` event, which the landing phase
    follows once a second estimate confirms it) to ``landed`` (or the end)."""
    landing = np.flatnonzero(tr.phase == LANDING)
    if not len(landing) or tr.weight <= 0:
        return np.zeros(0), np.zeros(0)
    i0 = int(landing[0])
    if "touchdown" in tr.events:  # a row's sensors are read one timestep before its time
        i0 = min(i0, int(np.searchsorted(tr.time - tr.timestep, tr.events["touchdown"] - 1e-9)))
    i1 = int(np.searchsorted(tr.time, tr.events["landed"])) + 1 if "landed" in tr.events else len(tr.time)
    t_ms = (tr.time[i0:i1] - tr.time[i0]) * 1000.0
    return t_ms, np.sum(tr.ground_force[i0:i1], axis=1) / tr.weight


LANDING_HEADROOM = 1.35  # the landing figure's y range over its highest line (the legend's room)
LANDING_STYLE = {"hard": ("C0", "hard (compliant)"), "soft": ("C3", "soft (SoftLanding)")}


def landing_caption(trials: int = LANDING_TRIALS, seed: int = LANDING_SEED) -> str:
    return (
        "Vertical ground force through the landing (both wheels, touchdown to landed), hard "
        "against soft landing of each BOTP plan; dashed: the constant-force bound 1 + h/D, with "
        "D = the plan's landing leg length minus the lowest safe leg length (spec.leg.min_length); "
        f"soft landings by botp.optimize_landing, {trials} trials, seed {seed}"
    )


def landing_figure(cases: Sequence[tuple[Landing, dict[str, Trajectory]]]) -> Any:
    """One panel per height: the landing ground force (BW) against the time from touchdown
    (ms), hard and soft, each with its bound ``1 + h/D`` (dashed, D in the legend)."""
    from matplotlib.figure import Figure

    ncols = min(len(cases), 2)
    nrows = math.ceil(len(cases) / ncols)
    fig = Figure(figsize=(6.0 * ncols, 3.6 * nrows + 0.5), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrows, ncols, sharey=True, squeeze=False)).ravel()
    for ax, (row, trs) in zip(axes, cases, strict=False):
        strokes = {"hard": row.hard_stroke, "soft": row.soft_stroke}
        for name, tr in trs.items():
            colour, label = LANDING_STYLE[name]
            t_ms, force = landing_force_bw(tr)
            m = row.hard if name == "hard" else row.soft
            peak = "" if m is None else f", peak {m.landing_peak_force_bw:.1f} BW"
            ax.plot(t_ms, force, colour, lw=1.0, label=f"{label}{peak}")
            d = strokes[name]
            if d is not None:
                bound = force_bound_bw(row.height, d)
                ax.axhline(
                    bound,
                    color=colour,
                    ls="--",
                    lw=0.9,
                    label=f"bound {bound:.1f} BW (D = {1000 * d:.0f} mm)",
                )
        ax.axhline(1.0, color="0.5", lw=0.6, ls=":")
        ax.set_title(f"h = {row.height:.2f} m", fontsize=10, loc="left")
        ax.set_xlabel("time from touchdown (ms)")
        ax.set_ylabel("ground force (body weights)")
        ax.legend(fontsize=7.5, loc="upper right")
    for ax in axes[len(cases) :]:
        ax.set_visible(False)
    top = max(max(line.get_ydata(orig=False).max() for line in ax.get_lines()) for ax in axes[: len(cases)])
    axes[0].set_ylim(0.0, LANDING_HEADROOM * top)  # shared: room above the highest line for the legend
    fig.suptitle(
        "Landing ground force, both wheels; dashed: constant-force bound 1 + h/D,\n"
        "D = landing leg length - spec.leg.min_length of the plan flown; dotted: 1 body weight",
        fontsize=10,
    )
    return fig


def _pair(hard: float, soft: float | None, fmt: str) -> str:
    """``hard / soft`` in ``fmt``; ``-`` for a missing soft value."""
    return f"{hard:{fmt}} / {'-' if soft is None else format(soft, fmt)}"


def landing_table(landings: Sequence[Landing]) -> list[str]:
    """The markdown rows of the landing comparison, one per height (hard / soft)."""
    lines = [
        "| height (m) | peak force, hard / soft (BW) | bound 1 + h/D, hard / soft (BW) | "
        "D, hard / soft (mm) | stroke used, hard / soft (mm) | bounces | "
        "landing torque step (N·m/ms) | settle (s) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in landings:

        def soft(key: str, r: Landing = r) -> float | None:
            return None if r.soft is None else getattr(r.soft, key)

        d_soft = None if r.soft_stroke is None else 1000 * r.soft_stroke
        used_soft = None if r.soft is None else 1000 * r.soft.landing_stroke
        lines.append(
            f"| {r.height:.2f} | "
            f"{_pair(r.hard.landing_peak_force_bw, soft('landing_peak_force_bw'), '.2f')} | "
            f"{_pair(r.hard_bound_bw, r.soft_bound_bw, '.2f')} | "
            f"{_pair(1000 * r.hard_stroke, d_soft, '.0f')} | "
            f"{_pair(1000 * r.hard.landing_stroke, used_soft, '.0f')} | "
            f"{_pair(r.hard.landing_bounces, soft('landing_bounces'), 'd')} | "
            f"{_pair(r.hard.landing_torque_step, soft('landing_torque_step'), '.2f')} | "
            f"{_pair(r.hard.settle_time, soft('settle_time'), '.2f')} |"
        )
    return lines
