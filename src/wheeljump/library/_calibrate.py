"""Calibration: speed-ratio knots between the grid heights, so an interpolated plan flies to
its height.
"""

from __future__ import annotations

from dataclasses import replace

from wheeljump import botp, metrics, plans, sim
from wheeljump.robot import RobotSpec

from ._entries import Library, model_speed

CALIBRATION_TOLERANCE = 2e-4  # |height error| a calibrated knot is put within
CALIBRATION_STEPS = 5  # simulations per knot at most
REFINE_TOLERANCE = botp.Settings.tolerance  # |height error| at an interval's midpoint that splits it
CALIBRATION_RESOLUTION = 0.0005  # m: intervals shorter than twice this are not split
REACH_TOLERANCE = 0.01  # |height error| left after calibrating beyond which a height is out
# of reach (measured: a step of the simulated height straddled by the secant leaves <= 0.9 %)


def calibrate(spec: RobotSpec, lib: Library) -> tuple[Library, int]:
    """Speed-ratio knots between the grid heights, so the interpolated plan flies to its
    height (see :mod:`wheeljump.library`); (the calibrated library, the simulations it took).

    Each grid interval is tested at its midpoint with the interpolation as it stands; a
    miss beyond :data:`REFINE_TOLERANCE` is calibrated there (secant on the ratio, the
    plan otherwise as interpolated) and both halves are tested in turn, down to
    :data:`CALIBRATION_RESOLUTION`, unless the height stays out of reach
    (:data:`REACH_TOLERANCE`). Smooth stretches cost one simulation; a posture change
    between neighbours or a step in the simulated height (the contact letting go a time
    step earlier) gets knots close on both sides.
    """
    knots: dict[float, float] = {}  # height m -> speed ratio, between the grid heights
    runs = 0

    def ratio_at(h: float) -> float:
        return replace(lib, calibration=tuple(sorted(knots.items()))).ratio_at(h)

    def refine(lo: float, hi: float) -> None:
        nonlocal runs
        if hi - lo < 2 * CALIBRATION_RESOLUTION:
            return
        h = round(0.5 * (lo + hi), 10)
        p = lib.posture_at(h)
        v_model = model_speed(spec, h, p)

        def error(ratio: float) -> float:
            nonlocal runs
            runs += 1
            tr = sim.jump(spec, plans.botp_plan(spec, replace(p, takeoff_speed=v_model * ratio)))
            return metrics.jump_metrics(tr, h).height_error

        r0 = ratio_at(h)
        e0 = error(r0)
        if abs(e0) <= REFINE_TOLERANCE:
            return
        r1 = r0 * (1.0 + e0) ** -0.5
        e1 = error(r1)
        best = min((abs(e0), r0), (abs(e1), r1))
        for _ in range(CALIBRATION_STEPS - 2):
            if abs(e1) <= CALIBRATION_TOLERANCE or e1 == e0:
                break
            r0, e0, r1 = r1, e1, r1 - e1 * (r1 - r0) / (e1 - e0)
            e1 = error(r1)
            best = min(best, (abs(e1), r1))
        knots[h] = best[1]
        if best[0] <= REACH_TOLERANCE:  # else out of the plans' reach here: no closer look
            refine(lo, h)
            refine(h, hi)

    for lo, hi in zip(lib.heights, lib.heights[1:], strict=False):
        refine(lo, hi)
    return replace(lib, calibration=tuple(sorted(knots.items()))), runs
