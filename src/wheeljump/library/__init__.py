"""Jump parameter library: the best BOTP plan per height, and a plan for any height between.

A library holds, per grid height, the plan BOTP found (its parameters and
metrics) for one robot (its spec hash) and one profile family.

**Building: continuation.** The heights are optimized from the top down; each
study starts from the optimum of the height above (enqueued as its first trial,
then BOTP's usual warm start), and its answer is the plan closest in posture and
shape to that neighbour's among those within :data:`KEEP_POSTURE_GAIN` of the
study's least objective. Measured on the default robot (``bench/library_dense.py``):
independent studies leave neighbours in different postures, and between them the
interpolated plan misses by up to 0.7 %; continued ones share a posture wherever
it costs less than 2 % and need fewer trials per height.

**Interpolating** a height between grid points, in the coordinates the search used:

- posture (squat and tuck lengths), tuck time and the profile's shape: a
  monotone cubic (PCHIP) per parameter over height, so no overshoot between
  grid points (constant where neighbours share a posture);
- the take-off speed as its ratio to the refined W-JBD model's speed for the
  interpolated posture and height (PCHIP of the ratio through the grid and the
  calibration knots): the model carries the height dependence, the ratio the
  few per cent the simulation differs by.

- the soft landing (``laws.SoftLanding``, when every entry has one with the same
  parameters: :func:`build_landings`): its landing length and each of its parameters by
  the same PCHIP over height; otherwise the interpolated plan lands hard
  (``laws.CompliantLanding``, landing length = squat length), as libraries without
  landings always have.

**Calibration** (in the build, none at jump time): each grid interval is tested
at its midpoint; where the interpolated plan misses by more than
:data:`REFINE_TOLERANCE` the ratio is calibrated there and both halves are
tested in turn (:func:`calibrate`). ``library check`` then jumps every 2.5 mm.

Files are JSON (``kind: wheeljump-library``), written atomically after every
finished height, so an interrupted build leaves the last good file; building
again with the same storage resumes each height's study.

Layout (the public face here, one concept per private module): ``_entries`` (:class:`Entry`,
:class:`Library` and its interpolation, :func:`model_speed`, the file: :func:`save`,
:func:`load`, :func:`load_previous`), ``_heights`` (:func:`parse_heights`), ``_build``
(:func:`continuation_order`, :func:`keep_posture`, :func:`build`), ``_calibrate``
(:func:`calibrate`), ``_runs`` (:func:`build_runs`), ``_landings`` (:func:`build_landings`)
and ``_check`` (:func:`check`, :func:`summary`).
"""

from ._build import (
    KEEP_POSTURE_GAIN,
    BuildProgress,
    build,
    continuation_order,
    keep_posture,
    posture_distance,
    searched_values,
)
from ._calibrate import (
    CALIBRATION_RESOLUTION,
    CALIBRATION_STEPS,
    CALIBRATION_TOLERANCE,
    REACH_TOLERANCE,
    REFINE_TOLERANCE,
    calibrate,
)
from ._check import CHECK_STEP, ENERGY_DROP_TOLERANCE, check, dense_heights, energy_drop, jump_at, summary
from ._entries import KIND, VERSION, Entry, Library, load, load_previous, model_speed, save
from ._heights import parse_heights
from ._landings import LANDING_SPAN, TAKEOFF_TOLERANCE, LandingReport, build_landings
from ._landings import _takeoff as _takeoff
from ._runs import build_runs

__all__ = [
    "CALIBRATION_RESOLUTION",
    "CALIBRATION_STEPS",
    "CALIBRATION_TOLERANCE",
    "CHECK_STEP",
    "ENERGY_DROP_TOLERANCE",
    "KEEP_POSTURE_GAIN",
    "KIND",
    "LANDING_SPAN",
    "REACH_TOLERANCE",
    "REFINE_TOLERANCE",
    "TAKEOFF_TOLERANCE",
    "VERSION",
    "BuildProgress",
    "Entry",
    "LandingReport",
    "Library",
    "build",
    "build_landings",
    "build_runs",
    "calibrate",
    "check",
    "continuation_order",
    "dense_heights",
    "energy_drop",
    "jump_at",
    "keep_posture",
    "load",
    "load_previous",
    "model_speed",
    "parse_heights",
    "posture_distance",
    "save",
    "searched_values",
    "summary",
]
