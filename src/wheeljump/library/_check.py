"""Checking a library: jumps at heights between its grid points and their summary."""

from __future__ import annotations

import math
from typing import Any

from wheeljump import metrics, plans, sim
from wheeljump.robot import RobotSpec

from ._entries import Library

CHECK_STEP = 0.0025  # m between the heights `library check` jumps at by default
ENERGY_DROP_TOLERANCE = 0.02  # energy "monotone in height": no drop beyond this share


def dense_heights(lib: Library, step: float = CHECK_STEP) -> list[float]:
    """Every ``step`` m over the library's range, both ends included."""
    lo, hi = lib.range
    n = int(math.floor((hi - lo) / step + 1e-9)) + 1
    return [round(lo + i * step, 10) for i in range(n)]


def jump_at(spec: RobotSpec, lib: Library, height: float):
    """(plan parameters, trajectory, metrics) of the library's jump to ``height`` (m)."""
    p = lib.params_at(spec, height)
    tr = sim.jump(spec, plans.botp_plan(spec, p))
    return p, tr, metrics.jump_metrics(tr, height)


def check(spec: RobotSpec, lib: Library, heights: list[float] | None = None) -> list[dict]:
    """Jump at ``heights`` (default :func:`dense_heights`) with interpolated plans; one row each."""
    rows = []
    for h in heights if heights is not None else dense_heights(lib):
        p, _, m = jump_at(spec, lib, lib.check_height(h))
        rows.append(
            {
                "height": h,
                "height_error": m.height_error,
                "energy": m.energy,
                "max_torque_step": m.max_torque_step,
                "landed": m.landed,
                "recontacts": m.recontacts,
                "landing_peak_force_bw": m.landing_peak_force_bw,
                "landing_bounces": m.landing_bounces,
                "takeoff_speed": p.takeoff_speed,
            }
        )
    return rows


def energy_drop(heights: list[float], energies: list[float]) -> float:
    """The largest relative fall of the energy (J) from any height to a higher one: 0 for a
    curve monotone in height."""
    drop, top = 0.0, -math.inf
    for _, e in sorted(zip(heights, energies, strict=True)):
        top = max(top, e)
        drop = max(drop, (top - e) / top)
    return drop


def summary(rows: list[dict]) -> dict[str, Any]:
    """Of :func:`check`'s rows: heights, landed, re-contacts, median, p95 and worst |height
    error| (relative), the energy's largest fall with height and whether it is within
    :data:`ENERGY_DROP_TOLERANCE`, the landings' worst peak ground force (body weights,
    over the landed jumps; nan if none landed) and their bounces."""
    import numpy as np

    err = np.abs([r["height_error"] for r in rows])
    drop = energy_drop([r["height"] for r in rows], [r["energy"] for r in rows])
    peaks = [r["landing_peak_force_bw"] for r in rows if r["landed"]]
    return {
        "heights": len(rows),
        "landed": sum(bool(r["landed"]) for r in rows),
        "recontacts": sum(int(r["recontacts"]) for r in rows),
        "median_abs_error": float(np.median(err)),
        "p95_abs_error": float(np.percentile(err, 95)),
        "worst_abs_error": float(np.max(err)),
        "worst_height": float(rows[int(np.argmax(err))]["height"]),
        "energy_drop": drop,
        "energy_monotone": drop <= ENERGY_DROP_TOLERANCE,
        "worst_landing_peak_force_bw": float(max(peaks)) if peaks else math.nan,
        "landing_bounces": sum(int(r["landing_bounces"]) for r in rows),
    }
