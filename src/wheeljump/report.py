"""Tables and figures (matplotlib).

Figures are built on :class:`matplotlib.figure.Figure` directly, not through
pyplot, so importing or plotting selects no backend and opens no window: it works
headless and leaves a caller's own matplotlib setup (a notebook's, a GUI's) alone.
"""

from __future__ import annotations

import io
import sys
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from wheeljump.files import write_bytes_atomic
from wheeljump.trajectory import PHASE_NAMES, Trajectory

PHASE_COLOURS = ("#ffffff", "#fde0c5", "#d6eaf8", "#d5f5e3")


def _shade_phases(ax: Axes, tr: Trajectory) -> None:
    ph = tr.phase
    if len(ph) == 0:
        return
    edges = np.flatnonzero(np.diff(ph)) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [len(ph) - 1]])
    for a, b in zip(starts, ends, strict=True):
        p = int(ph[a])
        if p:
            ax.axvspan(tr.time[a], tr.time[b], color=PHASE_COLOURS[p], lw=0, label=PHASE_NAMES[p])


def plot_trajectory(tr: Trajectory, out: str | Path) -> None:
    """Wheel and body height, knee torque and knee angle over time, jump phases shaded."""
    fig = Figure(figsize=(7, 7.5), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    ax = axes[0]
    _shade_phases(ax, tr)
    ax.plot(tr.time, tr.body_height, label="body CoM height")
    ax.plot(tr.time, tr.wheel_bottom.min(axis=1), label="wheel bottom (lower wheel)")
    ax.set_ylabel("height (m)")
    handles, labels = ax.get_legend_handles_labels()
    seen = dict(zip(labels, handles, strict=True))
    ax.legend(seen.values(), seen.keys(), fontsize=8, loc="upper right")
    ax = axes[1]
    _shade_phases(ax, tr)
    ax.plot(tr.time, tr.knee_torque[:, 0], label="applied (left)")
    ax.plot(tr.time, tr.knee_torque_cmd[:, 0], "--", lw=0.8, label="commanded (left)")
    ax.set_ylabel("knee torque (N·m)")
    ax.legend(fontsize=8, loc="lower right")
    ax = axes[2]
    _shade_phases(ax, tr)
    ax.plot(tr.time, np.pi - tr.knee_angle[:, 0], label="alpha (left), pi = straight")
    ax.set_ylabel("knee angle alpha (rad)")
    ax.set_xlabel("time (s)")
    ax.legend(fontsize=8, loc="lower right")
    save_figure(fig, out)


def save_figure(fig: Figure, out: str | Path, dpi: int = 130) -> None:
    """Write ``fig`` as a PNG to ``out`` atomically; a pyplot figure is closed after."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    if "matplotlib.pyplot" in sys.modules:  # pyplot keeps its figures until closed
        sys.modules["matplotlib.pyplot"].close(fig)
    write_bytes_atomic(out, buf.getvalue())


__all__ = ["PHASE_COLOURS", "plot_trajectory", "save_figure"]
