"""Wall time of one full jump episode (stance, squat, push, flight, landing, recovery).

    python bench/episode_time.py [--repeats N]

Writes bench/results/episode_time.json and prints a summary.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from pathlib import Path

import mujoco

from wheeljump import plans, robot, sim
from wheeljump.files import write_json_atomic


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args()
    spec = robot.RobotSpec()
    plan = plans.velocity_plan(spec, 0.3)
    sim.jump(spec, plan)  # warm-up: model compile, caches
    walls, steps = [], 0
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        tr = sim.jump(spec, plan)
        walls.append(time.perf_counter() - t0)
        steps = len(tr.time)
    # raw mj_step for the same number of steps
    m = mujoco.MjModel.from_xml_string(__import__("wheeljump.model").model.mjcf(spec))
    d = mujoco.MjData(m)
    t0 = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(m, d)
    raw = time.perf_counter() - t0
    out = {
        "machine": platform.platform(), "python": platform.python_version(),
        "episode_steps": steps, "episode_sim_time_s": steps * spec.sim.timestep,
        "episode_wall_ms_median": 1000 * statistics.median(walls),
        "episode_wall_ms_min": 1000 * min(walls),
        "raw_mj_step_ms_same_steps": 1000 * raw,
        "control_loop_cost_ratio": statistics.median(walls) / raw,
    }
    path = Path(__file__).parent / "results" / "episode_time.json"
    write_json_atomic(path, out)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
