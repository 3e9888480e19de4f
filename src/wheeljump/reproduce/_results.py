"""The results: one row per height and method, the headline ratios, and the paper's."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from wheeljump import metrics

PAPER = {
    "height_error_reduction": 0.823,
    "energy_reduction": 0.269,
    "trials_to_converge": 40,
    "botp_height_error": 0.002,
}


@dataclass(frozen=True)
class Row:
    height: float
    method: str
    m: metrics.JumpMetrics
    trials: int | None = None  # finished trials of the study (BOTP)
    trial_of_best: int | None = None
    trials_to_tolerance: int | None = None

    def as_dict(self) -> dict[str, Any]:
        return {
            "height": self.height,
            "method": self.method,
            **self.m.as_dict(),
            "trials": self.trials,
            "trial_of_best": self.trial_of_best,
            "trials_to_tolerance": self.trials_to_tolerance,
        }


def headline(rows: list[Row]) -> dict[str, float | None]:
    w = {r.height: r for r in rows if r.method == "wjbd"}
    b = {r.height: r for r in rows if r.method == "botp"}
    hs = sorted(set(w) & set(b))
    if not hs:
        return {}
    e_w = np.mean([abs(w[h].m.height_error) for h in hs])
    e_b = np.mean([abs(b[h].m.height_error) for h in hs])
    ttt = [b[h].trials_to_tolerance for h in hs]
    return {
        "height_error_reduction": float(1 - e_b / e_w) if e_w > 0 else None,
        "energy_reduction": float(1 - np.mean([b[h].m.energy / w[h].m.energy for h in hs])),
        "pushoff_energy_reduction": float(
            1 - np.mean([b[h].m.pushoff_energy / w[h].m.pushoff_energy for h in hs])
        ),
        "mean_trials_to_tolerance": (
            float(np.mean(np.array([n for n in ttt if n is not None], dtype=float)))
            if None not in ttt
            else None
        ),
        "mean_trial_of_best": float(np.mean(np.array([b[h].trial_of_best for h in hs], dtype=float))),
        "mean_abs_height_error_wjbd": float(e_w),
        "mean_abs_height_error_botp": float(e_b),
    }
