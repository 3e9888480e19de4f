"""A library's rolling jumps: the take-off paths of its plans at a grid of speeds."""

from __future__ import annotations

from dataclasses import replace

from wheeljump import motion, moving, plans, rolling
from wheeljump.robot import RobotSpec

from ._entries import Library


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
