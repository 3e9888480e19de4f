"""Squat from 0.40 to 0.20 m and back, one second each way: the stance controller's acceptance run.

    python bench/squat_cycle.py [--high 0.40] [--low 0.20] [--move-time 1.0]

Writes bench/results/squat_cycle.json and prints it.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from wheeljump import robot, sim
from wheeljump.controller import Controller, ControllerConfig
from wheeljump.files import dumps_json, write_json_atomic
from wheeljump.mujoco_plant import MujocoPlant


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--high", type=float, default=0.40)
    ap.add_argument("--low", type=float, default=0.20)
    ap.add_argument("--move-time", type=float, default=1.0)
    a = ap.parse_args()
    spec = robot.RobotSpec()
    simulator = MujocoPlant(spec)
    simulator.reset(a.high)
    ctrl = Controller(spec, dataclasses.replace(ControllerConfig(), stance_length=a.high))
    t_down, t_up = 0.5, 1.0 + a.move_time

    def hook(c, st):
        if abs(st.t - t_down) < 1e-9:
            c.set_height(a.low, st.t, a.move_time)
        if abs(st.t - (t_up + 0.5)) < 1e-9:
            c.set_height(a.high, st.t, a.move_time)
        return False

    tr = sim.run(simulator, ctrl, t_up + a.move_time + 1.5, hook)
    out = {
        "high": a.high,
        "low": a.low,
        "move_time_s": a.move_time,
        "fell": bool(tr.fell),
        "diverged": tr.diverged,
        "max_pitch_rad": float(np.abs(tr.pitch).max()),
        "drift_m": float(abs(tr.axle_x[-1].mean() - tr.axle_x[0].mean())),
    }
    write_json_atomic(Path(__file__).parent / "results" / "squat_cycle.json", out)
    print(dumps_json(out, indent=2))


if __name__ == "__main__":
    main()
