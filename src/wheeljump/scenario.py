"""The scenario of one jump: in place, rolling at a speed, or over a step or an obstacle.

A :class:`Scenario` holds what a jump is asked to be: the robot, how its plan is made for a
height, the speed it rolls at, the scene and the crossing of its first feature, and, over a
feature, a library's take-off paths and a robust take-off for perturbed robots. :func:`run`
chooses the episode and flies it:

- standing (speed 0, flat ground): :func:`wheeljump.sim.jump`;
- rolling on flat ground: :func:`wheeljump.rolling.rolling_jump`;
- over a feature: :func:`wheeljump.crossing.jump_over` (the take-off point and apex planned on
  the nominal robot, from the library's :class:`~wheeljump.moving.RunGrid` if it has one,
  for the robust take-off's robots too).

A wrong combination of a scenario's fields raises :class:`ScenarioError`, whose message
names the fields (and can name them as a caller's options instead). This module sits above
the episodes and plans it chooses from (:mod:`sim`, :mod:`rolling`, :mod:`crossing`,
:mod:`library`, :mod:`botp`): none of them imports it.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from wheeljump import botp, moving, reach, sim
from wheeljump import library as library_mod
from wheeljump.controller import JumpPlan
from wheeljump.crossing import jump_over
from wheeljump.errors import SpelledError
from wheeljump.mujoco_plant import OnStep
from wheeljump.robot import RobotSpec
from wheeljump.rolling import rolling_jump
from wheeljump.scene import FLAT, Scene
from wheeljump.trajectory import Trajectory

if TYPE_CHECKING:
    from pathlib import Path

MAX_ROBUST_TAKEOFF = 100  # perturbed robots a robust take-off may be planned for


class ScenarioError(SpelledError):
    """A wrong combination of a :class:`Scenario`'s fields.

    The message names the fields (``robust_takeoff``, ``perturb``); a caller with other
    names for them (a command line's options) spells it its own way with :meth:`spelled`.
    """

    python_names = {"feature": "a scene with a step or an obstacle and the crossing of it"}


def takeoff_settings(robust_takeoff: int = 0, perturb: float | None = None) -> botp.Settings:
    """The settings that draw a robust take-off's ``robust_takeoff`` robots (perturbation
    scale ``perturb``, None: :class:`botp.Settings`'s default; seed 0), checked.

    Raises:
        ScenarioError: a count out of [0, :data:`MAX_ROBUST_TAKEOFF`], or a scale without
            robots.
        InputError: a scale out of [0, 1].
    """
    if not 0 <= robust_takeoff <= MAX_ROBUST_TAKEOFF:
        raise ScenarioError(
            lambda a: (
                f"{a('robust_takeoff', None)} must be a number of robots in [0, {MAX_ROBUST_TAKEOFF}], "
                f"got {robust_takeoff}"
            )
        )
    if perturb is not None and not robust_takeoff:
        raise ScenarioError(
            lambda a: (
                f"{a('perturb', None)} sets up the {a('robust_takeoff', None)} robots; "
                f"add {a('robust_takeoff', 'K')}"
            )
        )
    scale = botp.Settings().perturb if perturb is None else perturb
    settings = botp.Settings(robust_samples=robust_takeoff, perturb=scale)
    settings.check()
    return settings


@dataclass(frozen=True)
class Scenario:
    """One jump as asked for: in place, rolling, or over the first feature of a scene.

    Attributes:
        spec: the robot (the plan's and the simulated one).
        make_plan: the jump plan for a wheel clearance (m), checked by the caller
            (:func:`wheeljump.reach.check_height`); over a feature it is called for each
            apex the planner tries.
        height: the wheel clearance (m) on flat ground; over a feature the crossing's
            (``crossing.clearance``, raised by the planner when the wheels would not clear).
        speed: the forward speed (m/s) the robot rolls at; 0 on flat ground jumps in place.
        scene: the steps and obstacles on the floor.
        crossing: the crossing of the scene's first feature (:func:`moving.first_crossing`);
            None on flat ground.
        library: a jump library (a file, or one :func:`wheeljump.library.load` read) whose take-off
            paths (its ``runs``, if it was built with speeds) plan a jump over a feature
            without calibration runs; the plans still come from ``make_plan``.
        robust_takeoff: over a feature, also choose the take-off point and apex for this
            many perturbed robots (:func:`takeoff_settings`).
        perturb: the perturbation scale of those robots (None: the default, 0.2).
    """

    spec: RobotSpec
    make_plan: Callable[[float], JumpPlan]
    height: float
    speed: float = 0.0
    scene: Scene = FLAT
    crossing: moving.Crossing | None = None
    library: str | Path | library_mod.Library | None = None
    robust_takeoff: int = 0
    perturb: float | None = None

    def __post_init__(self) -> None:
        takeoff_settings(self.robust_takeoff, self.perturb)
        if self.robust_takeoff and self.crossing is None:
            raise ScenarioError(
                lambda a: (
                    f"{a('robust_takeoff', None)} plans a jump over a feature: give {a('feature', None)}"
                )
            )
        if self.scene.flat != (self.crossing is None):
            raise ScenarioError(
                lambda a: (
                    f"{a('crossing', None)} is the crossing of {a('scene', None)}'s first feature "
                    f"(moving.first_crossing), None on flat ground"
                )
            )

    @property
    def in_place(self) -> bool:
        """Standing on flat ground: the jump :func:`sim.jump` flies."""
        return self.speed == 0.0 and self.scene.flat


@dataclass(frozen=True)
class Flown:
    """A scenario's jump as :func:`run` flew it.

    Attributes:
        trajectory: the episode.
        height: the wheel clearance (m) jumped to: the scenario's, or over a feature the
            apex the planner chose.
        speed: the forward speed (m/s) rolled at (0 in place; before a faster approach and
            after the landing over a feature).
        run: the flat-ground run a rolling jump was planned on (None in place).
        run_up: the run-up flown (None in place).
        crossing: the crossing flown over a feature: its apex, take-off point and approach
            speed (None on flat ground).
        robust_takeoff: the perturbed robots the take-off was planned for too.
    """

    trajectory: Trajectory
    height: float
    speed: float = 0.0
    run: moving.JumpRun | None = None
    run_up: moving.RunUp | None = None
    crossing: moving.Crossing | None = None
    robust_takeoff: int = 0

    @property
    def approach_speed(self) -> float:
        """m/s the run-up rolls at to the push: faster than :attr:`speed` when the jump at
        the roll's speed would not get over the feature."""
        return (self.crossing.approach_speed if self.crossing is not None else None) or self.speed

    @property
    def takeoff_x(self) -> float | None:
        """m: where the push starts on the flat-ground run's path (None: no take-off point)."""
        if self.run is None or self.run_up is None or self.run_up.push_at is None:
            return None
        return self.run.x_at(self.run_up.push_at)

    @property
    def apex_distance(self) -> float | None:
        """m from the push to the apex on the flat-ground run (None in place)."""
        return None if self.run is None else self.run.apex_distance

    def as_dict(self) -> dict:
        """What the jump adds to its metrics: nothing in place; the speed and apex distance
        rolling; over a feature the approach speed, take-off point and robust take-off too."""
        if self.run is None:
            return {}
        if self.crossing is None:
            return {"speed": self.speed, "apex_distance": self.apex_distance}
        return {
            "speed": self.speed,
            "approach_speed": self.approach_speed,
            "takeoff_x": self.takeoff_x,
            "apex_distance": self.apex_distance,
            "robust_takeoff": self.robust_takeoff,
        }


def run(scenario: Scenario, on_step: OnStep | None = None) -> Flown:
    """Choose the scenario's episode and fly it, calling ``on_step`` (a renderer's) with
    the MjData after each physics step of the episode returned.

    Raises:
        InputError: the plan, the library or the planner refuses (e.g. no take-off point
            carries the wheels over the feature, a height outside the library's grid).
    """
    s = scenario
    if s.in_place:
        return Flown(sim.jump(s.spec, s.make_plan(s.height), on_step=on_step), s.height)
    if s.crossing is None:
        tr, run_, run_up = rolling_jump(s.spec, s.make_plan(s.height), s.speed, on_step=on_step)
        return Flown(tr, s.height, s.speed, run_, run_up)
    make_run, top = _takeoff_paths(s, s.crossing)
    robots = botp.robots(s.spec, takeoff_settings(s.robust_takeoff, s.perturb))
    tr, run_, run_up, flown = jump_over(
        s.spec,
        s.make_plan,
        s.speed,
        s.scene,
        s.crossing,
        top,
        on_step=on_step,
        make_run=make_run,
        robots=robots,
    )
    return Flown(tr, flown.clearance, s.speed, run_, run_up, flown, s.robust_takeoff)


def _takeoff_paths(
    s: Scenario, crossing: moving.Crossing
) -> tuple[Callable[[float, JumpPlan], moving.JumpRun] | None, float]:
    """The library's take-off paths at the scenario's speed (None: calibration runs) and the
    highest apex (m) the planner may raise to: the robot's reach, within the library's range."""
    top = reach.reachable_max(s.spec)
    if s.library is None:
        return None, top
    lib = library_mod.load(s.library, s.spec) if isinstance(s.library, str | os.PathLike) else s.library
    grid = lib.runs
    if grid is None:
        return None, top
    grid.at(crossing.clearance, s.speed)  # out of its grid: one line, before any simulation

    def make_run(height: float, _plan: JumpPlan) -> moving.JumpRun:
        return grid.at(height, s.speed)

    return make_run, min(top, lib.range[1])
