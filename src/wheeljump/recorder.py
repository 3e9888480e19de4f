"""Records an episode on any plant: one row per control period, a column per name.

Each row is the controller's phase and estimate (:class:`~wheeljump.state_estimation.Estimate`)
and the plant's :class:`~wheeljump.plant.Truth` of the period; :meth:`Recorder.trajectory`
turns the rows into the columns of :data:`wheeljump.trajectory.COLUMNS`, each taken from the
truth's field of the same name (``phase`` and the ``*_estimate`` columns from the
controller), so every estimate sits beside the truth it estimates. Rows are kept in Python
lists while the episode runs (cheaper than writing numpy arrays a row at a time).
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from wheeljump.plant import Plant, Truth
from wheeljump.state_estimation import Estimate
from wheeljump.trajectory import COLUMNS, Trajectory

# the columns the controller gives; the plant's truth gives the rest
FROM_CONTROLLER = ("phase", "body_vz_estimate", "ground_force_estimate")
#: Truth field index of each column the plant gives
TRUTH_FIELD = {name: Truth._fields.index(name) for name in COLUMNS if name not in FROM_CONTROLLER}


class Recorder:
    """The rows of one episode on ``plant``, then its :class:`~wheeljump.trajectory.Trajectory`."""

    def __init__(self, plant: Plant) -> None:
        self.plant = plant
        # (phase, estimate, the plant's truth) per control period
        self.rows: list[tuple[int, Estimate, Truth]] = []
        self._truth, self._append = plant.truth, self.rows.append

    def add(self, phase: int, estimate: Estimate) -> None:
        """Record the period just stepped: the controller's ``phase`` and ``estimate`` (of the
        read that started it) and the plant's truth."""
        self._append((phase, estimate, self._truth()))

    def trajectory(self) -> Trajectory:
        """The recorded columns, with the plant's timestep, weight (N) and scene."""
        n = len(self.rows)
        phases, estimates, truths = zip(*self.rows, strict=True) if n else ((), (), ())
        fields = list(zip(*truths, strict=True)) if n else [()] * len(Truth._fields)
        cols: dict[str, Any] = {
            "phase": np.array(phases, dtype=int),
            "body_vz_estimate": np.array([e.body_vz for e in estimates], dtype=float),
            "ground_force_estimate": np.array([e.wheel_force for e in estimates], dtype=float).reshape(n, 2),
        }
        for name, i in TRUTH_FIELD.items():
            if COLUMNS[name][1] == 1:
                cols[name] = np.array(fields[i], dtype=float)
            else:  # (left, right) pairs
                flat = itertools.chain.from_iterable(fields[i])
                cols[name] = np.fromiter(flat, dtype=float, count=2 * n).reshape(n, 2)
        spec, scene = self.plant.spec, self.plant.scene
        return Trajectory(
            **cols,
            timestep=self.plant.timestep,
            weight=spec.total_mass * spec.gravity,  # N, the plant's
            scene=scene.as_dict() if not scene.flat else {},
        )
