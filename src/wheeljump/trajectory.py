"""The recorded time series of one episode: a plain dataclass of arrays, saved as NPZ or CSV."""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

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
}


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
    events: dict[str, float] = field(default_factory=dict)
    timestep: float = 0.001
    fell: bool = False
    diverged: str | None = None  # reason, if the simulation blew up

    def save(self, path: str | Path) -> None:
        """Write NPZ (``.npz``) or CSV (anything else), atomically."""
        p = Path(path)
        if p.suffix == ".npz":
            buf = io.BytesIO()
            np.savez_compressed(
                buf, **{k: getattr(self, k) for k in COLUMNS},
                **{f"event_{k}": v for k, v in self.events.items()})
            write_bytes_atomic(p, buf.getvalue())
            return
        header, cols = [], []
        for k, (_, c) in COLUMNS.items():
            a = getattr(self, k)
            if c == 1:
                header.append(k)
                cols.append(a)
            else:
                header += [f"{k}_left", f"{k}_right"]
                cols += [a[:, 0], a[:, 1]]
        data = np.column_stack(cols)
        buf = io.StringIO()
        np.savetxt(buf, data, delimiter=",", header=",".join(header), comments="", fmt="%.9g")
        write_text_atomic(p, buf.getvalue())

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        p = Path(path)
        if p.suffix == ".npz":
            with np.load(p) as z:
                kw = {k: z[k] for k in COLUMNS}
                events = {k[6:]: float(z[k]) for k in z.files if k.startswith("event_")}
        else:
            raw = np.genfromtxt(p, delimiter=",", names=True)
            kw = {}
            for k, (_, c) in COLUMNS.items():
                kw[k] = raw[k] if c == 1 else np.column_stack([raw[f"{k}_left"], raw[f"{k}_right"]])
            events = {}
        t = kw["time"]
        if t.ndim != 1 or len(t) < 2 or any(kw[k].shape[:1] != t.shape for k in COLUMNS):
            raise ValueError(f"{p} has no time series (at least two rows of every column)")
        dt = float(t[1] - t[0])
        return cls(**kw, events=events, timestep=dt)


__all__ = ["COLUMNS", "FLIGHT", "LANDING", "PHASE_NAMES", "PUSH", "STANCE", "Trajectory"]
