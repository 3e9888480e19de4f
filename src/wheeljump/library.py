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
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from wheeljump import botp, metrics, motion, moving, plans, pool, profiles, reach, rolling, sim, wjbd
from wheeljump.botp._policy import finished_trials, is_feasible, trial_result  # a study's trials
from wheeljump.botp._settings import SPEED_BAND
from wheeljump.botp._space import search_space
from wheeljump.controller import ControllerConfig
from wheeljump.errors import InputError
from wheeljump.files import check_header, read_json, write_json_atomic
from wheeljump.robot import RobotSpec

KIND = "wheeljump-library"
VERSION = 1


@dataclass(frozen=True)
class Entry:
    """The optimized plan for one grid height."""

    height: float  # m, desired wheel clearance
    params: plans.BotpParams
    speed_ratio: float  # take-off speed / the refined W-JBD model's for this posture
    metrics: dict[str, Any]  # the replayed jump's metrics (:class:`metrics.JumpMetrics`)
    study: str
    n_trials: int
    landing_simulations: int = 0  # episodes its landing study simulated (0: none ran)

    def as_dict(self) -> dict[str, Any]:
        return {
            "height": self.height,
            "params": self.params.as_dict(),
            "speed_ratio": self.speed_ratio,
            "metrics": self.metrics,
            "study": self.study,
            "n_trials": self.n_trials,
            **({"landing_simulations": self.landing_simulations} if self.landing_simulations else {}),
        }


@dataclass(frozen=True)
class Library:
    robot_hash: str
    profile: str
    entries: tuple[Entry, ...]  # sorted by height
    calibration: tuple[tuple[float, float], ...] = ()  # (height m between grid heights, speed ratio)
    simulations: int = 0  # episodes simulated to build it (0: not recorded)
    runs: moving.RunGrid | None = None  # rolling jumps' runs over (grid height x speed)

    @property
    def heights(self) -> list[float]:
        return [e.height for e in self.entries]

    @property
    def range(self) -> tuple[float, float]:
        return self.entries[0].height, self.entries[-1].height

    def check_height(self, height: float) -> float:
        lo, hi = self.range
        if (
            not isinstance(height, int | float)
            or not math.isfinite(height)
            or not (lo - 1e-9 <= height <= hi + 1e-9)
        ):
            raise InputError(
                f"height must be within the library's range [{lo:g}, {hi:g}] m, "
                f"got {height!r}; build the library over a wider range"
            )
        return float(height)

    def params_at(self, spec: RobotSpec, height: float) -> plans.BotpParams:
        """The interpolated plan for ``height`` (m) (see the module docstring)."""
        height = self.check_height(height)
        for e in self.entries:
            if abs(e.height - height) < 1e-9:
                return e.params
        base = self.entries[0].params
        if len(self.entries) == 1:
            return base
        p = self.posture_at(height)
        return replace(p, takeoff_speed=model_speed(spec, height, p) * self.ratio_at(height))

    @property
    def soft(self) -> bool:
        """Whether every entry has a soft landing with the same parameters (then they are
        interpolated; otherwise the interpolated plans land hard)."""
        keys = {tuple(sorted(e.params.landing)) for e in self.entries}
        return len(keys) == 1 and keys != {()}

    def posture_at(self, height: float) -> plans.BotpParams:
        """The interpolated plan without its take-off speed (set to 1 m/s). It has no nominal
        apex and no momentum share (``flight_apex``, ``cut_share``): those are a nominal jump's
        measurements, which an interpolation between two jumps is not (on the nominal robot a
        blended one would move the jump the calibration put on its height), so the plan
        flies untrimmed and cuts on the body's speed."""
        base = self.entries[0].params
        x = {
            k: self._pchip([getattr(e.params, k) for e in self.entries], height)
            for k in ("squat_length", "tuck_length", "tuck_time")
        }
        shape = {k: self._pchip([e.params.shape[k] for e in self.entries], height) for k in base.shape}
        landing_length, landing = x["squat_length"], {}
        if self.soft:
            landing_length = self._pchip([e.params.landing_length for e in self.entries], height)
            landing = {
                k: self._pchip([e.params.landing[k] for e in self.entries], height) for k in base.landing
            }
        return plans.BotpParams(
            self.profile,
            1.0,
            x["squat_length"],
            x["tuck_length"],
            landing_length,
            shape,
            x["tuck_time"],
            landing=landing,
        )

    def ratio_at(self, height: float) -> float:
        """The take-off speed ratio to the W-JBD model's, through the grid and calibration knots."""
        knots = {e.height: e.speed_ratio for e in self.entries}
        knots.update(dict(self.calibration))
        hs = sorted(knots)
        return self._pchip([knots[h] for h in hs], height, hs)

    def _pchip(self, values: list[float], height: float, xs: list[float] | None = None) -> float:
        from scipy.interpolate import PchipInterpolator

        return float(PchipInterpolator(xs or self.heights, values)(height))

    def as_dict(self) -> dict[str, Any]:
        return {
            "kind": KIND,
            "version": VERSION,
            "robot_hash": self.robot_hash,
            "profile": self.profile,
            "entries": [e.as_dict() for e in self.entries],
            "calibration": [list(c) for c in self.calibration],
            "simulations": self.simulations,
            **({"runs": self.runs.as_dict()} if self.runs is not None else {}),
        }

    def run_at(self, height: float, speed: float) -> moving.JumpRun | None:
        """The rolling jump's run (take-off path) at ``height`` (m) and ``speed`` (m/s), or
        None when the library has no speeds (``library build --speeds``)."""
        return None if self.runs is None else self.runs.at(height, speed)


def model_speed(spec: RobotSpec, height: float, p: plans.BotpParams) -> float:
    """The refined W-JBD take-off speed threshold (m/s) of ``p``'s posture for ``height``."""
    return wjbd.solve_takeoff_speed(
        spec,
        lambda v: plans.make_profile(spec, replace(p, takeoff_speed=v)),
        height,
        p.squat_length,
        p.tuck_length,
        p.tuck_time,
        xtol=1e-4,
        brake_time=ControllerConfig.brake_time,
    )


def save(path: str | Path, lib: Library) -> None:
    write_json_atomic(path, lib.as_dict())


def load(path: str | Path, spec: RobotSpec) -> Library:
    """Read a library; refuse one made for another robot, or a damaged file."""
    p = Path(path)
    raw = read_json(p, "library file")
    doc = check_header(raw, p, KIND, VERSION, spec.hash(), "build one for this robot")
    try:
        entries = tuple(
            sorted(
                (
                    Entry(
                        float(e["height"]),
                        plans.BotpParams.from_dict(e["params"]),
                        float(e["speed_ratio"]),
                        dict(e["metrics"]),
                        str(e["study"]),
                        int(e["n_trials"]),
                        int(e.get("landing_simulations", 0)),
                    )
                    for e in doc["entries"]
                ),
                key=lambda e: e.height,
            )
        )
        cal = tuple((float(h), float(r)) for h, r in doc.get("calibration", []))
        lib = Library(
            str(doc["robot_hash"]),
            profiles.check_name(str(doc["profile"])),
            entries,
            cal,
            int(doc.get("simulations", 0)),
            moving.run_grid_from_dict(doc["runs"]) if "runs" in doc else None,
        )
    except (KeyError, TypeError, ValueError):
        raise InputError(f"library {p} is missing or has malformed fields") from None
    if not entries:
        raise InputError(f"library {p} has no heights yet (an interrupted first build?)")
    return lib


def load_previous(path: str | Path, spec: RobotSpec) -> Library | None:
    """The library at ``path`` if there is a readable one for ``spec`` (what a resumed build
    keeps of it: its soft landings), else None."""
    if not Path(path).is_file():
        return None
    try:
        return load(path, spec)
    except InputError:
        return None


def parse_heights(
    text: str, option: str = "--heights", what: str = "clearances in m", lowest: float | None = None
) -> list[float]:
    """``"0.15:0.50:0.05"`` (start:stop:step, stop included) or ``"0.2,0.3"`` -> values
    (m, or m/s for ``--speeds``), none below ``lowest`` when given."""
    try:
        if ":" in text:
            start, stop, step = (float(v) for v in text.split(":"))
            if not (step > 0 and stop >= start and math.isfinite(start + stop + step)):
                raise ValueError
            n = int(math.floor((stop - start) / step + 1e-9)) + 1
            values = [round(start + i * step, 10) for i in range(n)]
        else:
            values = [float(v) for v in text.split(",") if v.strip()]
        if lowest is not None and any(not v >= lowest for v in values):
            raise ValueError
    except ValueError:
        floor = "" if lowest is None else f", none below {lowest:g}"
        raise InputError(
            f"{option} must be start:stop:step (e.g. 0.15:0.50:0.05) or a comma "
            f"list (e.g. 0.2,0.3,0.4) of {what}{floor}, got {text!r}"
        ) from None
    if not values or len(values) > 200:
        raise InputError(f"{option} must give 1 to 200 values, got {len(values)}")
    return sorted(set(values))


# ---------------------------------------------------------------- building
KEEP_POSTURE_GAIN = 0.02  # relative objective a posture farther from the neighbour's must gain


def continuation_order(heights: list[float]) -> list[tuple[float, float | None]]:
    """(height, neighbour) pairs: the highest grid height first (no neighbour), then each
    lower one after the neighbour above it that it continues from. The top is searched
    on its own because its plan is the hardest (the most push torque left at lift-off)."""
    hs = sorted(heights, reverse=True)
    return [(h, hs[i - 1] if i else None) for i, h in enumerate(hs)]


def searched_values(e: Entry) -> dict[str, float]:
    """The neighbour's optimum in the search's coordinates (its speed ratio to the model)."""
    p = e.params
    ratio = min(max(e.speed_ratio - 1.0, -SPEED_BAND), SPEED_BAND)
    return {
        "speed_ratio": ratio,
        **p.shape,
        "squat_length": p.squat_length,
        "tuck_length": p.tuck_length,
        "tuck_time": p.tuck_time,
    }


def posture_distance(space: dict[str, tuple[float, float]], a: dict, b: dict) -> float:
    """Squared distance of two plans' posture and shape, each in units of its search range."""
    keys = [k for k in space if k not in ("speed_ratio", "takeoff_speed")]
    return sum(((a[k] - b[k]) / (space[k][1] - space[k][0])) ** 2 for k in keys)


def _flat(params: dict[str, Any]) -> dict[str, float]:
    return {**params["shape"], **{k: v for k, v in params.items() if k != "shape"}}


def keep_posture(trials, neighbour: Entry, space: dict[str, tuple[float, float]], tolerance: float):
    """The answer of a continued study: among its feasible trials within ``tolerance`` of the
    height whose objective is within :data:`KEEP_POSTURE_GAIN` of the least, the one
    closest in posture and shape to ``neighbour``'s (None if none is within tolerance)."""
    ok = [
        t
        for t in finished_trials(trials)
        if is_feasible(t) and abs(trial_result(t)["metrics"]["height_error"]) <= tolerance
    ]
    if not ok:
        return None
    least = min(t.value for t in ok)
    near = [t for t in ok if t.value <= least + KEEP_POSTURE_GAIN * abs(least)]
    mine = _flat(neighbour.params.as_dict())
    return min(
        near,
        key=lambda t: (posture_distance(space, _flat(trial_result(t)["params"]), mine), t.number),
    )


def _entry(spec: RobotSpec, height: float, res: botp.Result, trial=None) -> Entry:
    if trial is None:
        p, m = res.params, res.metrics
        assert p is not None and m is not None, "only a study with an answer makes an entry"
        stored = m.as_dict()
    else:
        result = trial_result(trial)
        p, stored = plans.BotpParams.from_dict(result["params"]), dict(result["metrics"])
    return Entry(height, p, p.takeoff_speed / model_speed(spec, height, p), stored, res.study, res.n_trials)


@dataclass
class BuildProgress:
    heights_done: int
    heights: int
    trials_done: int
    trials: int


def build(
    spec: RobotSpec,
    heights: list[float],
    settings: botp.Settings,
    storage_url: str,
    out: str | Path,
    workers: int = 1,
    on_progress: Callable[[BuildProgress], None] | None = None,
    continuation: bool = True,
) -> tuple[Library, bool]:
    """BOTP per height (resuming stored studies), ``workers`` processes on each height's
    study; the library file is rewritten after every finished height.

    With ``continuation`` the heights are optimized in :func:`continuation_order`: each
    study starts from its neighbour's optimum (enqueued first, then the usual warm start),
    and its answer is the plan closest in posture to the neighbour's unless a farther one
    gains more than :data:`KEEP_POSTURE_GAIN` (:func:`keep_posture`). Without, each height
    is searched on its own (the paper's setting).

    Returns (library, interrupted); ``library.simulations`` counts the episodes simulated
    for it (the studies' trials, one replay per height, the calibration).
    """
    import optuna

    for h in heights:
        reach.check_height(spec, h)
    settings.check()
    pool.check_workers(workers)
    storage = botp.open_storage(storage_url)
    space = search_space(spec, settings.profile, settings.narrowed)
    order = continuation_order(heights) if continuation else [(h, None) for h in sorted(heights)]
    names = {h: botp.study_name(spec, h, settings.profile) for h in heights}
    done: dict[float, Entry] = {}
    interrupted = False

    def report() -> None:
        if on_progress is None:
            return
        n = 0
        for name in names.values():
            try:
                trials = optuna.load_study(study_name=name, storage=storage).get_trials(deepcopy=False)
            except KeyError:  # not created yet
                continue
            n += min(settings.trials, len(finished_trials(trials)))
        on_progress(BuildProgress(len(done), len(heights), n, settings.trials * len(heights)))

    def library_now(calibration=(), simulations: int = 0) -> Library:
        entries = tuple(sorted(done.values(), key=lambda e: e.height))
        return Library(spec.hash(), settings.profile, entries, tuple(calibration), simulations)

    with pool.StopFlag() as flag:
        for h, nb in order:
            if flag.set:
                interrupted = True
                break
            neighbour = done.get(nb) if nb is not None else None
            if neighbour is not None and abs(neighbour.metrics["height_error"]) > settings.tolerance:
                neighbour = None  # a plan that missed its own height is no start for the next
            first = (searched_values(neighbour),) if neighbour is not None and settings.narrowed else ()
            botp.prepare(spec, h, settings, storage_url, names[h], False, workers, join=True, first=first)
            res = botp.run(spec, h, settings, storage_url, names[h], workers, on_trial=lambda _p: report())
            interrupted |= res.interrupted
            if res.params is None or res.interrupted:
                break
            trial = None
            if neighbour is not None:
                trials = optuna.load_study(study_name=names[h], storage=storage).get_trials(deepcopy=False)
                trial = keep_posture(trials, neighbour, space, settings.tolerance)
            done[h] = _entry(spec, h, res, trial)
            save(out, library_now())
            report()
        interrupted |= flag.set
    lib = library_now()
    if not interrupted and len(lib.entries) == len(heights):
        simulations = sum(e.n_trials + 1 for e in lib.entries)  # the trials and one replay each
        if len(lib.entries) >= 2:
            lib, n_calibration = calibrate(spec, lib)
            simulations += n_calibration
        lib = replace(lib, simulations=simulations)
        save(out, lib)
    return lib, interrupted


CALIBRATION_TOLERANCE = 2e-4  # |height error| a calibrated knot is put within
CALIBRATION_STEPS = 5  # simulations per knot at most
REFINE_TOLERANCE = botp.Settings.tolerance  # |height error| at an interval's midpoint that splits it
CALIBRATION_RESOLUTION = 0.0005  # m: intervals shorter than twice this are not split
REACH_TOLERANCE = 0.01  # |height error| left after calibrating beyond which a height is out
# of reach (measured: a step of the simulated height straddled by the secant leaves <= 0.9 %)


def calibrate(spec: RobotSpec, lib: Library) -> tuple[Library, int]:
    """Speed-ratio knots between the grid heights, so the interpolated plan flies to its
    height (see the module docstring); (the calibrated library, the simulations it took).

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


def build_runs(spec: RobotSpec, lib: Library, speeds: list[float]) -> tuple[Library, int]:
    """``lib`` with the runs of its plans rolling at ``speeds`` (m/s) at every grid height
    (:func:`rolling.flat_run`: the take-off paths of moving jumps, interpolated at jump time);
    (the library, the simulations it took)."""
    for v in speeds:
        motion.check_speed(v, "--speeds")
    rows = []
    for h in lib.heights:
        plan = plans.botp_plan(spec, lib.params_at(spec, h))
        rows.append(tuple(moving.resample(rolling.flat_run(spec, plan, v)[1]) for v in speeds))
    grid = moving.RunGrid(tuple(lib.heights), tuple(speeds), tuple(rows))
    n = len(lib.heights) * len(speeds)
    return replace(lib, runs=grid, simulations=lib.simulations + n), n


LANDING_SPAN = 0.5  # share of the way to each neighbouring grid height a landing must land from too
TAKEOFF_TOLERANCE = 1e-9  # |height error| change a soft landing may make (its law acts after the apex)


@dataclass(frozen=True)
class LandingReport:
    """What :func:`build_landings` did: entries with a soft landing (of them, kept from the
    previous file), left hard (no feasible soft landing), and the episodes it simulated."""

    soft: int
    kept: int
    hard: int
    simulations: int


def _takeoff(p: plans.BotpParams) -> plans.BotpParams:
    """``p`` landing hard, as a library's take-off studies leave it."""
    return replace(p, landing_length=p.squat_length, landing={})


def build_landings(
    spec: RobotSpec,
    lib: Library,
    trials: int = botp.LANDING_TRIALS,
    seed: int = 0,
    previous: Library | None = None,
    out: str | Path | None = None,
    continuation: bool = True,
    span: float = LANDING_SPAN,
) -> tuple[Library, LandingReport]:
    """``lib`` with a soft landing per entry (``botp.optimize_landing`` of ``trials`` for its
    take-off, ``seed``): where one is feasible the entry's params and metrics become the soft
    plan's (the take-off is the same: its height error is checked within
    :data:`TAKEOFF_TOLERANCE`), else the entry stays hard. An entry already searched, in
    ``lib`` or in ``previous`` with the same take-off (a resumed build), is kept, not redone.

    With ``continuation`` the heights go from the top down (:func:`continuation_order`) and
    each landing study tries its neighbour's soft landing first. Each landing must also
    land the library's (interpolated, calibrated) take-offs ``span`` of the way to the
    neighbouring grid heights (``takeoffs`` of ``botp.optimize_landing``; 0: only its own),
    so the interpolated landings between two grid heights blend two landings that both
    land there. ``lib.simulations`` gains every entry's landing simulations; ``out``, when
    given, is rewritten after every height.
    """
    searched = {e.height: e for e in lib.entries if e.landing_simulations}
    for e in previous.entries if previous is not None else ():
        mine = next((m for m in lib.entries if abs(m.height - e.height) < 1e-9), None)
        if (
            e.landing_simulations
            and mine is not None
            and mine.height not in searched
            and _takeoff(e.params) == mine.params
            and e.speed_ratio == mine.speed_ratio
        ):
            searched[mine.height] = replace(
                mine, params=e.params, metrics=e.metrics, landing_simulations=e.landing_simulations
            )
    kept = len(searched)
    done = dict(searched)
    by_height = {e.height: e for e in lib.entries}
    order = continuation_order(lib.heights) if continuation else [(h, None) for h in lib.heights]
    n = 0

    def library_now() -> Library:
        entries = tuple(done.get(e.height, e) for e in lib.entries)
        before = sum(e.landing_simulations for e in lib.entries)
        return replace(
            lib,
            entries=entries,
            simulations=lib.simulations - before + sum(e.landing_simulations for e in entries),
        )

    for h, nb in order:
        if h in done:
            continue
        e = by_height[h]
        neighbour = done.get(nb) if nb is not None else None
        start = (
            neighbour.params if neighbour is not None and continuation and neighbour.params.landing else None
        )
        i = lib.heights.index(h)
        around = [round(h + span * (o - h), 10) for o in lib.heights[max(i - 1, 0) : i + 2] if o != h]
        takeoffs = [(m, _takeoff(lib.params_at(spec, m))) for m in around] if span else []
        res = botp.optimize_landing(
            spec, h, _takeoff(e.params), trials, seed=seed, start=start, takeoffs=takeoffs
        )
        n_sims = res.n_trials * (1 + len(takeoffs))
        n += n_sims
        same = res.metrics is not None and (
            abs(res.metrics.height_error - e.metrics["height_error"]) <= TAKEOFF_TOLERANCE
        )  # else not this entry's take-off: it stays hard
        if res.params is not None and res.metrics is not None and same:
            done[h] = replace(e, params=res.params, metrics=res.metrics.as_dict(), landing_simulations=n_sims)
        else:
            done[h] = replace(e, params=_takeoff(e.params), landing_simulations=n_sims)
        if out is not None:
            save(out, library_now())
    new = library_now()
    soft = sum(bool(e.params.landing) for e in new.entries)
    return new, LandingReport(soft, kept, len(new.entries) - soft, n)


# ---------------------------------------------------------------- checking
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
