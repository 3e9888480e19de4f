"""A library's data: its entries (one optimized plan per grid height), the interpolation
between them, and its file (``kind: wheeljump-library``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from wheeljump import moving, plans, profiles, wjbd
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
        """The interpolated plan for ``height`` (m) (see :mod:`wheeljump.library`)."""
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
