"""Simulation speed: full jump episodes per second, against raw ``mj_step``.

    python bench/episode_time.py [--repeats 20] [--growth 200] [--parallel 100] [--out DIR]

- **Per episode** (W-JBD and velocity plans for 0.3 m, and the BOTP warm-start plan that
  the optimizer's first trial runs): the median wall time of ``sim.jump`` over ``--repeats``
  episodes in one process (one core: MuJoCo and the controller are single-threaded), as
  episodes/s and control steps/s (also by the process's CPU time, which other work on a
  shared machine disturbs less); and bare ``mj_step`` replaying the episode's recorded
  actuator inputs from the same start: the same physics for the same simulated time
  without the Python control loop. ``loop_cost_ratio`` = episode / raw stepping.
- **Growth**: ``--growth`` W-JBD episodes back to back in one process: the median time per
  episode of the first, middle and last ten, and the resident memory before and after (a
  leak or a slowdown shows as a ratio above 1).
- **Parallel**: ``--parallel`` episodes in each of 1 and of 2 worker processes at once; the
  episodes per second of all workers together, and their ratio (2 on 2 idle cores).

Writes ``episode_time.json`` to ``--out`` (bench/results) and prints it.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np

from wheeljump import plans, robot, sim
from wheeljump.botp._space import to_params, warm_start
from wheeljump.controller import ControllerConfig, JumpPlan
from wheeljump.files import dumps_json, write_json_atomic
from wheeljump.mujoco_plant import MujocoPlant

HEIGHT = 0.3  # m, desired wheel clearance of the timed jumps
WINDOW = 10  # episodes per window of the growth test


def _botp_warm_start(spec: robot.RobotSpec, height: float) -> JumpPlan:
    x = warm_start(spec, "sigmoid")[0]
    return plans.botp_plan(spec, to_params(spec, height, "sigmoid", x))


PLANS: dict[str, Callable[[robot.RobotSpec, float], JumpPlan]] = {
    "wjbd": plans.wjbd_plan,
    "velocity": plans.velocity_plan,
    "botp_warm_start": _botp_warm_start,
}


def replay_ms(
    spec: robot.RobotSpec, cfg: ControllerConfig, inputs: list[np.ndarray], repeats: int
) -> tuple[float, float]:
    """Median (wall, CPU) time (ms) of ``mj_step`` alone over the recorded actuator inputs."""
    s = MujocoPlant(spec)
    walls, cpus = [], []
    for _ in range(repeats):
        s.reset(cfg.stance_length)
        m, d = s.model, s.data
        t0, c0 = time.perf_counter(), time.process_time()
        for u in inputs:
            d.ctrl[:] = u
            mujoco.mj_step(m, d)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return 1000 * statistics.median(walls), 1000 * statistics.median(cpus)


def time_episode(spec: robot.RobotSpec, plan: JumpPlan, repeats: int) -> dict[str, float]:
    inputs: list[np.ndarray] = []
    sim.jump(spec, plan, on_step=lambda d: inputs.append(d.ctrl.copy()))  # warm-up; inputs
    walls, cpus = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        tr = sim.jump(spec, plan)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    wall_ms, cpu_ms = 1000 * statistics.median(walls), 1000 * statistics.median(cpus)
    raw_ms, raw_cpu_ms = replay_ms(spec, plan.config, inputs, repeats)
    steps = len(tr.time)
    return {
        "steps": steps,
        "sim_time_s": steps * spec.sim.timestep,
        "wall_ms_median": wall_ms,
        "wall_ms_min": 1000 * min(walls),
        "episodes_per_s": 1000 / wall_ms,
        "control_steps_per_s": 1000 * steps / wall_ms,
        "mj_step_replay_ms": raw_ms,
        "raw_steps_per_s": 1000 * len(inputs) / raw_ms,
        "control_loop_ms": wall_ms - raw_ms,
        "loop_cost_ratio": wall_ms / raw_ms,
        # CPU time of this process: less sensitive to other work on a shared machine
        "cpu_ms_median": cpu_ms,
        "episodes_per_cpu_s": 1000 / cpu_ms,
        "mj_step_replay_cpu_ms": raw_cpu_ms,
        "loop_cost_ratio_cpu": cpu_ms / raw_cpu_ms,
    }


def _rss_mb() -> float:
    """Resident memory of this process (MB), from /proc (Linux); NaN elsewhere."""
    try:
        pages = int(Path("/proc/self/statm").read_text().split()[1])
    except (OSError, IndexError, ValueError):
        return float("nan")
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def growth(spec: robot.RobotSpec, n: int) -> dict[str, object]:
    """Per-episode wall time over ``n`` W-JBD episodes in this process."""
    plan = PLANS["wjbd"](spec, HEIGHT)
    sim.jump(spec, plan)  # warm-up
    rss0 = _rss_mb()
    walls = []
    for _ in range(n):
        t0 = time.perf_counter()
        sim.jump(spec, plan)
        walls.append(1000 * (time.perf_counter() - t0))
    w = min(WINDOW, n)
    mid = (n - w) // 2
    first, middle, last = (
        statistics.median(walls[:w]),
        statistics.median(walls[mid : mid + w]),
        statistics.median(walls[-w:]),
    )
    return {
        "episodes": n,
        "window": w,
        "first_ms": first,
        "middle_ms": middle,
        "last_ms": last,
        "last_over_first": last / first,
        "rss_mb_start": rss0,
        "rss_mb_end": _rss_mb(),
        "wall_ms": walls,
    }


def _worker(n: int) -> float:
    """Episodes per second of ``n`` W-JBD episodes in this (fresh) process, after a warm-up."""
    spec = robot.RobotSpec()
    plan = PLANS["wjbd"](spec, HEIGHT)
    sim.jump(spec, plan)
    t0 = time.perf_counter()
    for _ in range(n):
        sim.jump(spec, plan)
    return n / (time.perf_counter() - t0)


def parallel(n: int) -> dict[str, float]:
    """Episodes per second with 1 and 2 worker processes, each running ``n`` episodes."""
    ctx = mp.get_context("spawn")
    rates = {}
    for workers in (1, 2):
        with ctx.Pool(workers) as pool:
            rates[workers] = pool.map(_worker, [n] * workers)
    one, two = sum(rates[1]), sum(rates[2])
    return {
        "episodes_per_worker": n,
        "episodes_per_s_1_process": one,
        "episodes_per_s_2_processes": two,
        "per_process_2": rates[2],
        "speedup_2_over_1": two / one,
    }


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--growth", type=int, default=200, help="episodes in one process")
    ap.add_argument("--parallel", type=int, default=100, help="episodes per worker process")
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = ap.parse_args(argv)
    spec = robot.RobotSpec()
    load0 = os.getloadavg()[0]
    episodes = {}
    for name, make in PLANS.items():
        episodes[f"{name}_{HEIGHT}"] = time_episode(spec, make(spec, HEIGHT), args.repeats)
    out = {
        "command": "python bench/episode_time.py " + " ".join(sys.argv[1:] if argv is None else argv),
        "machine": platform.platform(),
        "python": platform.python_version(),
        "mujoco": mujoco.__version__,
        "cores": os.cpu_count(),
        "repeats": args.repeats,
        "episodes": episodes,
        "growth": growth(spec, args.growth),
        "parallel": parallel(args.parallel),
        "load_average_start_end": [load0, os.getloadavg()[0]],
    }
    write_json_atomic(args.out / "episode_time.json", out)
    shown = {**out, "growth": {k: v for k, v in out["growth"].items() if k != "wall_ms"}}
    print(dumps_json(shown, indent=2))
    return out


if __name__ == "__main__":
    main()
