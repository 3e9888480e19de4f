"""Scripted sensor snapshots for the controller's unit tests.

The controller estimates the body's vertical speed and the wheels' ground forces from its
sensors (:class:`~wheeljump.state_estimation.StateEstimator`). A unit test of its phase
machine scripts them instead: a :class:`Sensed` snapshot carries them beside the sensors,
and a controller built with a :class:`ScriptedEstimator` reads them back as its estimate.
"""

from __future__ import annotations

from dataclasses import dataclass

from wheeljump.sensors import State
from wheeljump.state_estimation import Estimate


@dataclass(slots=True)
class Sensed(State):
    """A sensor snapshot with the estimate the test scripts for it."""

    body_vz: float = 0.0  # m/s
    wheel_force: tuple[float, float] = (0.0, 0.0)  # N (left, right)


class ScriptedEstimator:
    """The estimate a :class:`Sensed` snapshot carries (a plain State: the last one kept)."""

    def __init__(self) -> None:
        self.estimate = Estimate()

    def update(self, st: State) -> Estimate:
        if isinstance(st, Sensed):
            self.estimate = Estimate(st.body_vz, st.wheel_force, 0.0, st.wheel_force)
        return self.estimate

    def weigh(self, weight: float) -> None:
        pass
