"""Wall time of one full jump episode (stance, squat, push, flight, landing, recovery).

    python bench/episode_time.py [--repeats N]

Times ``sim.jump`` for the default robot with the W-JBD plan (the reference episode)
and the velocity baseline, both for 0.3 m. For each it also times bare ``mj_step``
replaying the episode's recorded actuator inputs from the same start: the same physics
without the Python control loop, so the difference is what the loop costs.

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
import numpy as np

from wheeljump import plans, robot, sim
from wheeljump.controller import ControllerConfig, JumpPlan
from wheeljump.files import write_json_atomic

HEIGHT = 0.3  # m, desired wheel clearance of the timed jumps
PLANS = {"wjbd": plans.wjbd_plan, "velocity": plans.velocity_plan}


def replay_ms(spec: robot.RobotSpec, inputs: list[np.ndarray], repeats: int) -> float:
    """Median wall time (ms) of ``mj_step`` alone over the recorded actuator inputs."""
    s = sim.Simulator(spec)
    walls = []
    for _ in range(repeats):
        s.reset(ControllerConfig().stance_length)
        m, d = s.model, s.data
        t0 = time.perf_counter()
        for u in inputs:
            d.ctrl[:] = u
            mujoco.mj_step(m, d)
        walls.append(time.perf_counter() - t0)
    return 1000 * statistics.median(walls)


def time_episode(spec: robot.RobotSpec, plan: JumpPlan, repeats: int) -> dict[str, float]:
    inputs: list[np.ndarray] = []
    sim.jump(spec, plan, on_step=lambda d: inputs.append(d.ctrl.copy()))  # warm-up; record inputs
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        tr = sim.jump(spec, plan)
        walls.append(time.perf_counter() - t0)
    wall_ms = 1000 * statistics.median(walls)
    raw_ms = replay_ms(spec, inputs, repeats)
    return {
        "steps": len(tr.time), "sim_time_s": len(tr.time) * spec.sim.timestep,
        "wall_ms_median": wall_ms, "wall_ms_min": 1000 * min(walls),
        "mj_step_replay_ms": raw_ms, "control_loop_ms": wall_ms - raw_ms,
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args()
    spec = robot.RobotSpec()
    episodes = {f"{name}_{HEIGHT}": time_episode(spec, make(spec, HEIGHT), args.repeats)
                for name, make in PLANS.items()}
    out = {"machine": platform.platform(), "python": platform.python_version(),
           "repeats": args.repeats, "episodes": episodes}
    path = Path(__file__).parent / "results" / "episode_time.json"
    write_json_atomic(path, out)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
