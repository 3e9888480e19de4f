"""Tables and figures (matplotlib).

Figures are built on :class:`matplotlib.figure.Figure` directly, not through
pyplot, so importing or plotting selects no backend and opens no window: it works
headless and leaves a caller's own matplotlib setup (a notebook's, a GUI's) alone.
"""

from __future__ import annotations

import io
import sys
from pathlib import Path
from typing import cast

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure, SubFigure
from matplotlib.patches import Rectangle

from wheeljump.files import write_bytes_atomic
from wheeljump.scene import Scene
from wheeljump.trajectory import PHASE_NAMES, Trajectory

PHASE_COLOURS = ("#ffffff", "#fde0c5", "#d6eaf8", "#d5f5e3")
SCENE_COLOURS = {"step": "#9bbf86", "obstacle": "#c2a486"}  # fill of the wheel path's features
PATH_PANEL_HEIGHT = 2.2  # in, the wheel path panel's share of the figure's height
PATH_PAD = 0.1  # m of room around the wheel path and the scene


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
    """Write :func:`trajectory_figure` of ``tr`` as a PNG to ``out``."""
    save_figure(trajectory_figure(tr), out)


def trajectory_figure(tr: Trajectory) -> Figure:
    """Wheel and body height, knee torque and knee angle over time, jump phases shaded; with
    steps or obstacles (``tr.scene``) a panel "wheel path" below: the lower wheel's lowest
    point over the axles' x, the steps and obstacles drawn to the same scale (m)."""
    from wheeljump import scene

    sc = scene.from_dict(tr.scene)
    if sc.flat:
        fig = Figure(figsize=(7, 7.5), layout="constrained")
        _time_panels(fig, tr)
        return fig
    fig = Figure(figsize=(7, 7.5 + PATH_PANEL_HEIGHT), layout="constrained")
    top, bottom = cast("np.ndarray", fig.subfigures(2, 1, height_ratios=(7.5, PATH_PANEL_HEIGHT)))
    _time_panels(top, tr)
    _wheel_path(bottom.subplots(), tr, sc)
    return fig


def _time_panels(fig: Figure | SubFigure, tr: Trajectory) -> None:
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


def _wheel_path(ax: Axes, tr: Trajectory, sc: Scene) -> None:
    """The lower wheel's lowest point (m) over the axles' mean x (m), over ``sc``'s steps and
    obstacles (filled), lift-off and touchdown marked; both axes to one scale."""
    from wheeljump.scene import Obstacle

    x, z = tr.axle_x.mean(axis=1), tr.wheel_bottom.min(axis=1)
    edges = [f.start for f in sc.features] + [f.end for f in sc.obstacles]  # a step runs on
    x_lo = min(float(x.min()), *edges) - PATH_PAD
    x_hi = max(float(x.max()), *edges) + PATH_PAD
    for f in sc.features:
        kind = "obstacle" if isinstance(f, Obstacle) else "step"
        width = min(f.end, x_hi) - f.start
        ax.add_patch(
            Rectangle(
                (f.start, 0.0), width, f.height, color=SCENE_COLOURS[kind], lw=0, label=f"{kind} {f.label()}"
            )
        )
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.plot(x, z, color="C1", label="wheel bottom (lower wheel)")
    for event, marker in (("liftoff", "^"), ("touchdown", "v")):
        if event in tr.events:
            i = min(int(np.searchsorted(tr.time, tr.events[event])), len(x) - 1)
            ax.plot(x[i], z[i], marker, color="C1", ms=6, label=event)
    top = max(float(z.max()), max(f.height for f in sc.features))
    ax.set(xlim=(x_lo, x_hi), ylim=(min(float(z.min()), 0.0) - PATH_PAD, top + PATH_PAD))
    ax.set_aspect("equal", adjustable="box")
    ax.set_title("wheel path", fontsize=10, loc="left")
    ax.set_xlabel("axle x (m)")
    ax.set_ylabel("height (m)")
    ax.legend(fontsize=8, loc="lower right", bbox_to_anchor=(1.0, 1.0), ncols=3, frameon=False)


def save_figure(fig: Figure, out: str | Path, dpi: int = 130) -> None:
    """Write ``fig`` as a PNG to ``out`` atomically; a pyplot figure is closed after."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    if "matplotlib.pyplot" in sys.modules:  # pyplot keeps its figures until closed
        sys.modules["matplotlib.pyplot"].close(fig)
    write_bytes_atomic(out, buf.getvalue())


__all__ = [
    "PATH_PAD",
    "PATH_PANEL_HEIGHT",
    "PHASE_COLOURS",
    "SCENE_COLOURS",
    "plot_trajectory",
    "save_figure",
    "trajectory_figure",
]
