"""The ground the robot rolls and jumps on: flat, with steps and box obstacles ahead. Pure.

Coordinates: ``x`` forward from the axle's start (m), ``z`` up from the floor (m). A
:class:`Step` of height ``S`` at distance ``D`` is a raised floor from ``x = D`` on (its
top flat, ``S`` high); an :class:`Obstacle` ``S`` high at ``D``, ``W`` deep, is a box from
``x = D`` to ``D + W``. Both span the robot's whole width. A :class:`Scene` is what the
MuJoCo model builds (:mod:`model`), the planner plans over (:mod:`rolling`) and the metrics
judge against (:mod:`metrics`). On the command line a step is ``S@D`` and an obstacle
``S@D:W`` (:func:`parse_step`, :func:`parse_obstacle`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wheeljump.errors import InputError

STEP_LENGTH = 20.0  # m, how far a step's raised floor reaches beyond its edge (the floor's size)


@dataclass(frozen=True)
class Step:
    """A raised floor ``height`` m high whose edge is ``distance`` m ahead of the start."""

    height: float  # m
    distance: float  # m

    @property
    def start(self) -> float:
        return self.distance

    @property
    def end(self) -> float:
        return self.distance + STEP_LENGTH

    def label(self) -> str:
        return f"{self.height:g}@{self.distance:g}"


@dataclass(frozen=True)
class Obstacle:
    """A box ``height`` m high from ``distance`` to ``distance + depth`` m ahead."""

    height: float  # m
    distance: float  # m
    depth: float  # m

    @property
    def start(self) -> float:
        return self.distance

    @property
    def end(self) -> float:
        return self.distance + self.depth

    def label(self) -> str:
        return f"{self.height:g}@{self.distance:g}:{self.depth:g}"


Feature = Step | Obstacle


@dataclass(frozen=True)
class Scene:
    """The steps and obstacles on the floor (none: flat ground)."""

    steps: tuple[Step, ...] = ()
    obstacles: tuple[Obstacle, ...] = ()

    @property
    def features(self) -> tuple[Feature, ...]:
        """Steps and obstacles, nearest first."""
        return tuple(sorted((*self.steps, *self.obstacles), key=lambda f: f.distance))

    @property
    def flat(self) -> bool:
        return not self.steps and not self.obstacles

    def ground_height(self, x: float) -> float:
        """Height (m) of the surface the wheels roll on at ``x`` (m)."""
        z = 0.0
        for f in self.features:
            if f.start <= x < f.end:
                z = max(z, f.height)
        return z

    def next_feature(self, x: float) -> Feature | None:
        """The first step or obstacle whose edge lies ahead of ``x`` (m), or None."""
        ahead = [f for f in self.features if f.distance > x]
        return ahead[0] if ahead else None

    def as_dict(self) -> dict[str, list[list[float]]]:
        return {
            "steps": [[s.height, s.distance] for s in self.steps],
            "obstacles": [[o.height, o.distance, o.depth] for o in self.obstacles],
        }


FLAT = Scene()


def from_dict(d: dict | None) -> Scene:
    """A scene from :meth:`Scene.as_dict` (None or empty: flat ground)."""
    if not d:
        return FLAT
    return Scene(
        tuple(Step(float(h), float(x)) for h, x in d.get("steps", [])),
        tuple(Obstacle(float(h), float(x), float(w)) for h, x, w in d.get("obstacles", [])),
    )


def _numbers(text: str, option: str, form: str, n: int) -> list[float]:
    sep = text.replace(":", "@").split("@")
    try:
        values = [float(v) for v in sep]
    except ValueError:
        values = []
    if len(values) != n or (n == 3 and ":" not in text) or not all(math.isfinite(v) for v in values):
        raise InputError(f"{option} must be {form} (numbers in m), got {text!r}")
    return values


def parse_step(text: str) -> Step:
    """``S@D`` -> :class:`Step` (``S`` > 0 high, edge ``D`` > 0 ahead); InputError otherwise."""
    h, x = _numbers(text, "--step", "S@D, a step S high whose edge is D ahead, e.g. 0.15@1.0", 2)
    if h <= 0 or x <= 0:
        raise InputError(f"--step {text!r}: the height and the distance must be > 0 m (S@D, e.g. 0.15@1.0)")
    return Step(h, x)


def parse_obstacle(text: str) -> Obstacle:
    """``S@D:W`` -> :class:`Obstacle` (all > 0); InputError otherwise."""
    h, x, w = _numbers(text, "--obstacle", "S@D:W, a box S high at D ahead, W deep, e.g. 0.10@1.5:0.10", 3)
    if h <= 0 or x <= 0 or w <= 0:
        raise InputError(
            f"--obstacle {text!r}: the height, distance and depth must be > 0 m (S@D:W, e.g. 0.10@1.5:0.10)"
        )
    return Obstacle(h, x, w)


def parse(steps: tuple[str, ...] = (), obstacles: tuple[str, ...] = ()) -> Scene:
    """The scene of the command-line ``--step`` and ``--obstacle`` values."""
    return Scene(tuple(parse_step(s) for s in steps), tuple(parse_obstacle(o) for o in obstacles))


def check(scene: Scene, start_clearance: float, highest: float) -> Scene:
    """``scene`` if the robot can start on flat ground and every feature is within a jump.

    Args:
        start_clearance: m, the least distance from the start to the first edge (the robot's
            half length and the run-up it needs).
        highest: m, the highest wheel clearance the robot can jump (minus the margin).

    Raises:
        InputError: a feature behind or under the robot, taller than the robot can jump
            onto, or overlapping another.
    """
    feats = scene.features
    for f in feats:
        if f.distance < start_clearance:
            raise InputError(
                f"{type(f).__name__.lower()} {f.label()} starts {f.distance:g} m ahead: it must be at "
                f"least {start_clearance:.2f} m ahead of the robot (its run-up)"
            )
        if f.height > highest:
            raise InputError(
                f"{type(f).__name__.lower()} {f.label()} is {f.height:g} m high: this robot can clear "
                f"at most {highest:.3f} m with the margin"
            )
    for a, b in zip(feats, feats[1:], strict=False):
        if isinstance(a, Step) or b.distance < a.end:
            raise InputError(
                f"{type(b).__name__.lower()} {b.label()} lies on or beyond "
                f"{type(a).__name__.lower()} {a.label()}: give one step last, obstacles before it, apart"
            )
    return scene


def wheel_gaps(feature: Feature, axle_x, bottom, wheel_radius: float):
    """The wheel's height (m) above ``feature``'s top where any part of it is over the top, per
    sample (nan where none is): the lowest point of the wheel's disc over ``[start, end]``.

    Args:
        axle_x: m, the axle's x per sample (array).
        bottom: m, the wheel's lowest point per sample (array; the disc upright).
        wheel_radius: m.

    Over a step only the samples up to the first whose axle passes its edge count (then
    the wheel is over the top, coming down on it); the rest are nan.
    """
    import numpy as np

    x, low = np.asarray(axle_x, float), np.asarray(bottom, float)
    nearest = np.clip(x, feature.start, feature.end)
    dx = np.abs(x - nearest)
    over = dx < wheel_radius
    lowest = low + wheel_radius - np.sqrt(np.maximum(wheel_radius**2 - dx**2, 0.0))
    gaps = np.where(over, lowest - feature.height, np.nan)
    if isinstance(feature, Step):
        past = np.flatnonzero(x >= feature.start)
        if len(past):
            gaps[past[0] + 1 :] = np.nan
    return gaps
