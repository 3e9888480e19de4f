"""Jump parameter library: the best BOTP plan per height, and a plan for any height between.

A library holds, per grid height, the plan BOTP found (its parameters and
metrics) for one robot (its spec hash) and one profile family. A plan for a
height between grid points is interpolated in the coordinates the search used:

- posture (squat and tuck lengths), tuck time and the profile's shape: a
  monotone cubic (PCHIP) per parameter over height, so no overshoot between
  grid points;
- the take-off speed as its ratio to the refined W-JBD model's speed for the
  interpolated posture and height (PCHIP of the ratio): the model carries the
  height dependence, the interpolated ratio carries the few per cent the
  simulation differs by.

Neighbouring optima can sit in different postures, and an interpolated posture
then needs a ratio neither neighbour has (measured: +0.5 to +3.3 % at the
midpoints of a 0.05 m grid). So the build *calibrates* the ratio at each midpoint:
a few simulations (secant on the ratio, no search over the plan) put the
interpolated plan on its height there, and the ratio is interpolated through the
grid and midpoint knots. ``library check`` then measures at the quarter points,
which no build step has seen.

Files are JSON (``kind: wheeljump-library``), written atomically after every
finished height, so an interrupted build leaves the last good file; building
again with the same storage resumes each height's study.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from wheeljump import botp, metrics, plans, pool, profiles, robot, sim, wjbd
from wheeljump.controller import ControllerConfig
from wheeljump.errors import InputError
from wheeljump.files import read_text, write_json_atomic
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

    def as_dict(self) -> dict[str, Any]:
        return {
            "height": self.height,
            "params": self.params.as_dict(),
            "speed_ratio": self.speed_ratio,
            "metrics": self.metrics,
            "study": self.study,
            "n_trials": self.n_trials,
        }


@dataclass(frozen=True)
class Library:
    robot_hash: str
    profile: str
    entries: tuple[Entry, ...]  # sorted by height
    calibration: tuple[tuple[float, float], ...] = ()  # (midpoint height m, speed ratio)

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

    def posture_at(self, height: float) -> plans.BotpParams:
        """The interpolated plan without its take-off speed (set to 1 m/s)."""
        base = self.entries[0].params
        x = {
            k: self._pchip([getattr(e.params, k) for e in self.entries], height)
            for k in ("squat_length", "tuck_length", "tuck_time")
        }
        shape = {k: self._pchip([e.params.shape[k] for e in self.entries], height) for k in base.shape}
        return plans.BotpParams(
            self.profile, 1.0, x["squat_length"], x["tuck_length"], x["squat_length"], shape, x["tuck_time"]
        )

    def ratio_at(self, height: float, calibrated: bool = True) -> float:
        """The take-off speed ratio to the W-JBD model's, through the grid (and midpoint
        calibration) knots."""
        knots = {e.height: e.speed_ratio for e in self.entries}
        if calibrated:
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
        }


def model_speed(spec: RobotSpec, height: float, p: plans.BotpParams) -> float:
    """The refined W-JBD take-off speed threshold (m/s) of ``p``'s posture for ``height``."""
    return wjbd.takeoff_speed_for(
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
    try:
        doc = json.loads(read_text(p, "library file"))
    except (json.JSONDecodeError, UnicodeDecodeError):
        raise InputError(f"library file {p} is not valid JSON (truncated or not a library)") from None
    if not isinstance(doc, dict) or doc.get("kind") != KIND:
        raise InputError(f"{p} is not a wheeljump library (expected kind {KIND!r})")
    if doc.get("robot_hash") != spec.hash():
        raise InputError(
            f"library {p} was made for robot {doc.get('robot_hash')}, not this robot "
            f"({spec.hash()}); build one for this robot or pass its --robot file"
        )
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
                    )
                    for e in doc["entries"]
                ),
                key=lambda e: e.height,
            )
        )
        cal = tuple((float(h), float(r)) for h, r in doc.get("calibration", []))
        lib = Library(str(doc["robot_hash"]), profiles.check_name(str(doc["profile"])), entries, cal)
    except (KeyError, TypeError, ValueError):
        raise InputError(f"library {p} is missing or has malformed fields") from None
    if not entries:
        raise InputError(f"library {p} has no heights yet (an interrupted first build?)")
    return lib


def parse_heights(text: str) -> list[float]:
    """``"0.15:0.50:0.05"`` (start:stop:step, stop included) or ``"0.2,0.3"`` -> heights (m)."""
    try:
        if ":" in text:
            start, stop, step = (float(v) for v in text.split(":"))
            if not (step > 0 and stop >= start and math.isfinite(start + stop + step)):
                raise ValueError
            n = int(math.floor((stop - start) / step + 1e-9)) + 1
            heights = [round(start + i * step, 10) for i in range(n)]
        else:
            heights = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InputError(
            f"--heights must be start:stop:step (e.g. 0.15:0.50:0.05) or a comma "
            f"list (e.g. 0.2,0.3,0.4) of clearances in m, got {text!r}"
        ) from None
    if not heights or len(heights) > 200:
        raise InputError(f"--heights must give 1 to 200 heights, got {len(heights)}")
    return sorted(set(heights))


# ---------------------------------------------------------------- building
def _entry(spec: RobotSpec, height: float, res: botp.Result) -> Entry:
    p, m = res.params, res.metrics
    assert p is not None and m is not None, "only a study with an answer makes an entry"
    return Entry(
        height, p, p.takeoff_speed / model_speed(spec, height, p), m.as_dict(), res.study, res.n_trials
    )


def _optimize_height(
    spec_dict: dict, height: float, settings: botp.Settings, storage_url: str, name: str
) -> tuple[float, botp.Result]:
    spec = robot.from_dict(spec_dict)
    res = botp.run(spec, height, settings, storage_url, name)
    return height, res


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
) -> tuple[Library, bool]:
    """BOTP per height (resuming stored studies), heights in parallel over ``workers``
    processes; the library file is rewritten after every finished height.

    Returns (library, interrupted).
    """
    import optuna

    for h in heights:
        plans.check_height(spec, h)
    settings.check()
    pool.check_workers(workers)
    storage = botp.open_storage(storage_url)
    names = {}
    for h in heights:  # a stored study is continued, by this or by another process
        name = botp.study_name(spec, h, settings.profile)
        botp.create_or_load(spec, h, settings, storage, name, resume=False, join=True)
        names[h] = name
    done: dict[float, Entry] = {}
    interrupted = False

    def finished(height: float, res: botp.Result) -> None:
        nonlocal interrupted
        interrupted |= res.interrupted
        if res.params is not None and not res.interrupted:
            done[height] = _entry(spec, height, res)
            save(
                out,
                Library(spec.hash(), settings.profile, tuple(sorted(done.values(), key=lambda e: e.height))),
            )

    def report() -> None:
        if on_progress is None:
            return
        n = 0
        for name in names.values():
            n += min(
                settings.trials,
                len(
                    botp.finished_trials(
                        optuna.load_study(study_name=name, storage=storage).get_trials(deepcopy=False)
                    )
                ),
            )
        on_progress(BuildProgress(len(done), len(heights), n, settings.trials * len(heights)))

    with pool.StopFlag() as flag:
        if workers == 1:
            for h in heights:
                if flag.set:
                    interrupted = True
                    break
                finished(h, botp.run(spec, h, settings, storage_url, names[h], on_trial=lambda _p: report()))
                report()
        else:
            jobs = [(robot.to_dict(spec), h, settings, storage_url, names[h]) for h in heights]
            for h, res in pool.imap(
                _optimize_height, jobs, workers, ordered=False, ignore_sigint=False, poll=report
            ):
                finished(h, res)
                report()
        interrupted |= flag.set
    entries = tuple(sorted(done.values(), key=lambda e: e.height))
    lib = Library(spec.hash(), settings.profile, entries)
    if not interrupted and len(entries) >= 2:
        lib = calibrate(spec, lib)
        save(out, lib)
    return lib, interrupted


CALIBRATION_TOLERANCE = 2e-4  # |height error| at a midpoint after calibration
CALIBRATION_STEPS = 5  # simulations per midpoint at most


def calibrate(spec: RobotSpec, lib: Library) -> Library:
    """Put the interpolated plan on its height at every midpoint (see the module docstring)."""
    knots = []
    for h in midpoints(lib.heights):
        p = lib.posture_at(h)
        v_model = model_speed(spec, h, p)

        def error(ratio: float, p=p, v_model=v_model, h=h) -> float:
            tr = sim.jump(spec, plans.botp_plan(spec, replace(p, takeoff_speed=v_model * ratio)))
            return metrics.jump_metrics(tr, h).height_error

        r0 = lib.ratio_at(h, calibrated=False)
        e0 = error(r0)
        r1 = r0 * (1.0 + e0) ** -0.5
        e1 = error(r1)
        best = min((abs(e0), r0), (abs(e1), r1))
        for _ in range(CALIBRATION_STEPS - 2):
            if abs(e1) <= CALIBRATION_TOLERANCE or e1 == e0:
                break
            r0, e0, r1 = r1, e1, r1 - e1 * (r1 - r0) / (e1 - e0)
            e1 = error(r1)
            best = min(best, (abs(e1), r1))
        knots.append((h, best[1]))
    return replace(lib, calibration=tuple(knots))


# ---------------------------------------------------------------- checking
def midpoints(heights: list[float]) -> list[float]:
    return [round(0.5 * (a + b), 10) for a, b in zip(heights, heights[1:], strict=False)]


def jump_at(spec: RobotSpec, lib: Library, height: float):
    """(plan parameters, trajectory, metrics) of the library's jump to ``height`` (m)."""
    p = lib.params_at(spec, height)
    tr = sim.jump(spec, plans.botp_plan(spec, p))
    return p, tr, metrics.jump_metrics(tr, height)


def quarter_points(heights: list[float]) -> list[float]:
    out = []
    for a, b in zip(heights, heights[1:], strict=False):
        out += [round(a + 0.25 * (b - a), 10), round(a + 0.75 * (b - a), 10)]
    return out


def check(spec: RobotSpec, lib: Library, heights: list[float] | None = None) -> list[dict]:
    """Jump at ``heights`` (default: the quarter points between grid heights, which neither
    the search nor the midpoint calibration saw) with interpolated plans; one row each."""
    rows = []
    for h in heights if heights is not None else quarter_points(lib.heights):
        p, _, m = jump_at(spec, lib, h)
        rows.append(
            {
                "height": h,
                "height_error": m.height_error,
                "energy": m.energy,
                "max_torque_step": m.max_torque_step,
                "landed": m.landed,
                "takeoff_speed": p.takeoff_speed,
            }
        )
    return rows
