"""The recorded time series of one episode: a plain dataclass of arrays, saved as NPZ or CSV."""

from __future__ import annotations

import io
import json
import zipfile
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from wheeljump.errors import InputError
from wheeljump.files import write_bytes_atomic, write_text_atomic

# Jump phases: the values of the ``phase`` column, and their names
STANCE, PUSH, FLIGHT, LANDING = 0, 1, 2, 3
PHASE_NAMES = ("stance", "push", "flight", "landing")

# Per-step columns: name -> (unit, number of columns)
COLUMNS: dict[str, tuple[str, int]] = {
    "time": ("s", 1),
    "phase": ("index into PHASE_NAMES", 1),
    "body_height": ("m, base CoM z", 1),
    "body_vz": ("m/s", 1),
    "body_x": ("m, base CoM x", 1),
    "pitch": ("rad", 1),
    "wheel_bottom": ("m, lowest point of each wheel (left, right)", 2),
    "axle_x": ("m, each axle's x (left, right)", 2),
    "hip_angle": ("rad", 2),
    "knee_angle": ("rad", 2),
    "knee_speed": ("rad/s", 2),
    "knee_torque_cmd": ("N·m, commanded", 2),
    "knee_torque": ("N·m, applied by the motor after its limits", 2),
    "hip_torque": ("N·m, applied", 2),
    "wheel_torque": ("N·m, applied", 2),
    "ground_force": ("N, normal contact force on each wheel", 2),
    "scene_force": ("N, normal force of the robot's contacts with a step's or obstacle's side or edge", 1),
    "body_vz_estimate": ("m/s, the controller's estimate of body_vz from its sensors", 1),
    "ground_force_estimate": ("N, the controller's estimate of ground_force (one period late)", 2),
}
# Columns a file saved before they existed may lack: they load as zeros
OPTIONAL_COLUMNS = ("scene_force", "body_vz_estimate", "ground_force_estimate")

FORMAT_VERSION = 1  # of the metadata (events, timestep, flags) a saved trajectory carries
_CSV_MARK = "# wheeljump trajectory"  # starts a CSV's first line, the metadata's JSON follows


@dataclass
class Trajectory:
    """Time series of one episode (SI units; see :data:`COLUMNS`) and its events (s)."""

    time: np.ndarray
    phase: np.ndarray
    body_height: np.ndarray
    body_vz: np.ndarray
    body_x: np.ndarray
    pitch: np.ndarray
    wheel_bottom: np.ndarray
    axle_x: np.ndarray
    hip_angle: np.ndarray
    knee_angle: np.ndarray
    knee_speed: np.ndarray
    knee_torque_cmd: np.ndarray
    knee_torque: np.ndarray
    hip_torque: np.ndarray
    wheel_torque: np.ndarray
    ground_force: np.ndarray
    scene_force: np.ndarray
    body_vz_estimate: np.ndarray
    ground_force_estimate: np.ndarray
    events: dict[str, float] = field(default_factory=dict)
    timestep: float = 0.001
    fell: bool = False
    diverged: str | None = None  # reason, if the simulation blew up
    predicted_apex: float | None = None  # m, the wheels' apex the controller predicted in flight
    cut_share: float | None = None  # the push's momentum per unit of body speed (Controller's)
    push_rate_ratio: float | None = None  # the push's body speed per unit of the leg's rate
    # (estimation.ApexEstimate.push_ratio)
    apex_track: tuple[tuple[float, float], ...] = ()  # (s after lift-off, m): the flight's later
    # predictions of the wheels' apex (Controller.apex_track)
    weight: float = 0.0  # N, the simulated robot's weight (0: not recorded)
    measured_weight: float = 0.0  # N, the weight the controller measured standing (0: not recorded)
    scene: dict = field(default_factory=dict)  # the ground's steps and obstacles (scene.Scene.as_dict)

    def save(self, path: str | Path) -> None:
        """Write NPZ (``.npz``) or CSV (anything else), atomically.

        Both keep everything: the time series, the events, the timestep and the
        ``fell`` / ``diverged`` flags. NPZ holds the arrays exactly and the rest as
        one JSON string under ``meta``. CSV starts with one comment line
        ``# wheeljump trajectory {json}`` holding the rest, then a line of column
        names (two-column series as ``name_left``, ``name_right``), then one row a
        step with 9 significant digits.
        """
        p = Path(path)
        if p.suffix == ".npz":
            binary = io.BytesIO()
            np.savez_compressed(
                binary, **{k: getattr(self, k) for k in COLUMNS}, meta=np.array(json.dumps(self._meta()))
            )
            write_bytes_atomic(p, binary.getvalue())
            return
        cols = []
        for k, (_, c) in COLUMNS.items():
            a = getattr(self, k)
            cols += [a] if c == 1 else [a[:, 0], a[:, 1]]
        data = np.column_stack(cols)
        buf = io.StringIO()
        buf.write(f"{_CSV_MARK} {json.dumps(self._meta())}\n")
        np.savetxt(buf, data, delimiter=",", header=",".join(_csv_names()), comments="", fmt="%.9g")
        write_text_atomic(p, buf.getvalue())

    def _meta(self) -> dict[str, Any]:
        return {
            "format": FORMAT_VERSION,
            "timestep": float(self.timestep),
            "fell": bool(self.fell),
            "diverged": self.diverged,
            "events": {k: float(v) for k, v in self.events.items()},
            "predicted_apex": self.predicted_apex,
            "cut_share": self.cut_share,
            "push_rate_ratio": self.push_rate_ratio,
            "apex_track": [list(pair) for pair in self.apex_track],
            "weight": float(self.weight),
            "measured_weight": float(self.measured_weight),
            "scene": self.scene,
        }

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a file :meth:`save` wrote (NPZ if the name ends in ``.npz``, else CSV).

        Files written before the metadata was stored (CSV without the comment line,
        NPZ with ``event_*`` arrays and no ``meta``) load too: their timestep is the
        first time step, the flags are false and a CSV's events are empty.

        Raises:
            InputError: the file is missing, unreadable or not a trajectory (the
                message names the file and what is wrong).
        """
        p = Path(path)
        try:
            kw, meta = _load_npz(p) if p.suffix == ".npz" else _load_csv(p)
        except FileNotFoundError:
            raise InputError(f"trajectory file not found: {p}") from None
        except OSError as e:
            raise InputError(f"cannot read trajectory {p}: {e.strerror or e}") from None
        except (ValueError, KeyError, zipfile.BadZipFile, UnicodeDecodeError) as e:
            lines = [line.strip() for line in str(e).splitlines() if line.strip()] or [type(e).__name__]
            reason = lines[1] if lines[0].startswith("Some errors") and len(lines) > 1 else lines[0]
            raise InputError(f"{p} is not a wheeljump trajectory: {reason}") from None
        t = kw["time"]
        if t.ndim != 1 or len(t) < 2 or any(kw[k].shape[:1] != t.shape for k in COLUMNS):
            raise InputError(
                f"{p} is not a wheeljump trajectory: no time series (at least two rows of every column)"
            )
        if not np.all(np.isfinite(t)):
            raise InputError(f"{p} is not a wheeljump trajectory: its time column is not all numbers")
        bad = [k for k, (_, c) in COLUMNS.items() if kw[k].shape[1:] != (() if c == 1 else (c,))]
        if bad:
            raise InputError(f"{p} is not a wheeljump trajectory: wrong shape of {', '.join(bad)}")
        kw["phase"] = kw["phase"].astype(int)
        try:
            events = {str(k): float(v) for k, v in meta.get("events", {}).items()}
            timestep = float(meta["timestep"]) if "timestep" in meta else float(t[1] - t[0])
            diverged = meta.get("diverged")
            apex = meta.get("predicted_apex")
            share = meta.get("cut_share")
            ratio = meta.get("push_rate_ratio")
            return cls(
                **kw,
                events=events,
                timestep=timestep,
                fell=bool(meta.get("fell", False)),
                diverged=None if diverged is None else str(diverged),
                predicted_apex=None if apex is None else float(apex),
                cut_share=None if share is None else float(share),
                push_rate_ratio=None if ratio is None else float(ratio),
                apex_track=tuple((float(t), float(a)) for t, a in meta.get("apex_track", [])),
                weight=float(meta.get("weight", 0.0)),
                measured_weight=float(meta.get("measured_weight", 0.0)),
                scene=dict(meta.get("scene") or {}),
            )
        except (TypeError, ValueError, AttributeError) as e:
            raise InputError(f"{p} is not a wheeljump trajectory: bad metadata ({e})") from None


def _csv_names() -> list[str]:
    names = []
    for k, (_, c) in COLUMNS.items():
        names += [k] if c == 1 else [f"{k}_left", f"{k}_right"]
    return names


def _missing(names: Iterable[str], have: Iterable[str]) -> None:
    have = set(have)
    gone = [n for n in names if n not in have]
    if gone:
        more = f" and {len(gone) - 3} more" if len(gone) > 4 else ""
        raise ValueError(f"no column {', '.join(gone[:3] if more else gone)}{more}")


def _load_npz(p: Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    with open(p, "rb") as f, np.load(f) as z:
        _missing([k for k in COLUMNS if k not in OPTIONAL_COLUMNS], z.files)
        kw = {k: z[k] for k in COLUMNS if k in z.files}
        n = len(kw["time"])
        kw.update(
            {
                k: np.zeros((n, COLUMNS[k][1]) if COLUMNS[k][1] > 1 else n)
                for k in OPTIONAL_COLUMNS
                if k not in kw
            }
        )
        if "meta" in z.files:
            meta = json.loads(str(z["meta"]))
        else:  # saved before the metadata was kept: events only
            meta = {"events": {k[6:]: float(z[k]) for k in z.files if k.startswith("event_")}}
    if not isinstance(meta, dict):
        raise ValueError("its metadata is not a JSON object")
    return kw, meta


def _load_csv(p: Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    text = p.read_text()
    first, _, rest = text.partition("\n")
    meta: dict[str, Any] = {}
    skip = 0
    if first.startswith("#"):
        if not first.startswith(_CSV_MARK):
            raise ValueError(f"first line {first[:40]!r} is not {_CSV_MARK!r} and its metadata")
        try:
            meta = json.loads(first[len(_CSV_MARK) :])
        except json.JSONDecodeError as e:
            raise ValueError(f"the metadata on line 1 is not JSON ({e})") from None
        if not isinstance(meta, dict):
            raise ValueError("the metadata on line 1 is not a JSON object")
        skip = 1
    if not (rest if skip else text).strip():
        raise ValueError("no column names and no rows")
    raw = np.genfromtxt(io.StringIO(text), delimiter=",", names=True, skip_header=skip)
    have = raw.dtype.names or ()
    _missing([n for n in _csv_names() if n not in OPTIONAL_COLUMNS], have)
    kw = {}
    for k, (_, c) in COLUMNS.items():
        if k in OPTIONAL_COLUMNS and (k if c == 1 else f"{k}_left") not in have:
            n = np.atleast_1d(raw["time"]).shape[0]
            kw[k] = np.zeros((n, c) if c > 1 else n)
        else:
            kw[k] = raw[k] if c == 1 else np.column_stack([raw[f"{k}_left"], raw[f"{k}_right"]])
    return kw, meta


__all__ = ["COLUMNS", "OPTIONAL_COLUMNS", "FLIGHT", "LANDING", "PHASE_NAMES", "PUSH", "STANCE", "Trajectory"]
