"""Records an episode on any plant: one row per control period, a column per name.

Each row is the controller's phase and the plant's :class:`~wheeljump.plant.Truth` of the
period; :meth:`Recorder.trajectory` turns the rows into the columns of
:data:`wheeljump.trajectory.COLUMNS`, each taken from the truth's field of the same name
(``phase`` from the controller). Rows are kept in Python lists while the episode runs
(cheaper than writing numpy arrays a row at a time).
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from wheeljump.plant import Plant, Truth
from wheeljump.trajectory import COLUMNS, Trajectory

FROM_CONTROLLER = ("phase",)  # the columns the controller gives; the plant's truth gives the rest
#: Truth field index of each column the plant gives
TRUTH_FIELD = {name: Truth._fields.index(name) for name in COLUMNS if name not in FROM_CONTROLLER}


class Recorder:
    """The rows of one episode on ``plant``, then its :class:`~wheeljump.trajectory.Trajectory`."""

    def __init__(self, plant: Plant) -> None:
        self.plant = plant
        self.rows: list[tuple[int, Truth]] = []  # (phase, the plant's truth) per control period
        self._truth, self._append = plant.truth, self.rows.append

    def add(self, phase: int) -> None:
        """Record the period just stepped: the controller's ``phase`` and the plant's truth."""
        self._append((phase, self._truth()))

    def trajectory(self) -> Trajectory:
        """The recorded columns, with the plant's timestep, weight (N) and scene."""
        n = len(self.rows)
        phases, truths = zip(*self.rows, strict=True) if n else ((), ())
        fields = list(zip(*truths, strict=True)) if n else [()] * len(Truth._fields)
        cols: dict[str, Any] = {"phase": np.array(phases, dtype=int)}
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
