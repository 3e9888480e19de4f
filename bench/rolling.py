"""Rolling balance and jumps while rolling: onto steps and over an obstacle.

    python bench/rolling.py [--library docs/rolling/library.json] [--pairs 10] [--seed 0]
                            [--drives-samples 20] [--drives-library docs/rolling/library-2ms.json]
                            [--out bench/results]

Measures, on the built-in default robot unless said:

- ``stand``: ``sim.stand`` rolling at 0.5 / 1.0 / 1.5 m/s for 5 s: the speed's RMS error
  after the first second, the largest pitch, falls (as ``wheeljump stand --speed V``);
- ``steps``: ``wheeljump jump --speed 1.0 --step S@1.0`` for S = 0.15, 0.25, 0.35 m, the
  obstacle ``--speed 1.5 --obstacle 0.10@1.5:0.10`` and Upkie's 0.10 m step at 0.5, 0.8
  and 1.0 m/s (W-JBD plans; the take-off point from the plan's own flat-ground run with the
  jump's run-up, checked on the nominal robot, from a faster approach if need be):
  landed on, hit, edge clearance, speed before and one second after landing (or the
  planner's refusal);
- ``drives``: the three default-robot step jumps planned for drives with a 2 ms command
  delay (W-JBD; with ``--drives-library``, a library of that robot, e.g.
  ``docs/rolling/library-2ms.json``, its BOTP plans and rolling runs too), flown by
  ``--drives-samples`` robots whose drives differ (delay +-1 ms, a torque lag up to 4 ms:
  ``perturbations.drive_ranges``): the share that lands on the step without a hit and
  the edge clearance's spread; each plan also with a robust take-off
  (``crossing.plan_over(..., robots=...)``, ``jump --robust-takeoff``) planned for
  ``ROBUST_TAKEOFF_ROBOTS`` other draws of the same ranges, with its apex and nominal edge;
- ``slow``: the default robot onto 0.16 and 0.30 m steps at 0.5 m/s (the slow end);
- ``speed_effect``: with ``--library``, its BOTP plans (made in place) jumped while rolling
  on flat ground at 0 / 0.5 / 1.0 / 1.5 m/s: the height error and energy (why the library
  keeps one plan per height and the speed only in its take-off paths);
- ``library``: with ``--library`` (a library built with ``library build --speeds``), jumps
  onto steps at ``--pairs`` seeded random (step height 0.15-0.35 m, speed 0.6-1.5 m/s)
  pairs, the take-off path interpolated from the library (no calibration simulation).

Writes ``rolling.json`` to ``--out``.
"""

from __future__ import annotations

import argparse
import math
import platform
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from wheeljump import (
    botp,
    crossing,
    library,
    metrics,
    moving,
    perturbations,
    plans,
    reach,
    robot,
    scenario,
    scene,
    sim,
)
from wheeljump import robustness as rb
from wheeljump.errors import InputError
from wheeljump.files import write_json_atomic
from wheeljump.plant import Disturbance
from wheeljump.trajectory import Trajectory

MARGIN = moving.DEFAULT_MARGIN  # m
STAND_SPEEDS = (0.5, 1.0, 1.5)  # m/s
STAND_TIME = 5.0  # s
STEP_HEIGHTS = (0.15, 0.25, 0.35)  # m, at 1.0 m ahead, rolling at 1.0 m/s
SLOW_STEPS = (0.16, 0.30)  # m, at 1.25 m ahead, rolling at 0.5 m/s
NOMINAL_DELAY = 0.002  # s, the spec's motor_delay of the drives replay
ROBUST_TAKEOFF_ROBOTS = 8  # training robots (other draws of the same drive ranges) of the robust take-off
SPEED_EFFECT_HEIGHTS = (0.2, 0.3, 0.4)  # m
SPEED_EFFECT_SPEEDS = (0.0, 0.5, 1.0, 1.5)  # m/s
PAIR_STEPS = (0.15, 0.35)  # m, the library check's step heights (uniform)
PAIR_SPEEDS = (0.6, 1.5)  # m/s, its speeds (uniform; below ~0.6 m/s the default robot's flight
# barely carries its wheels over an edge: bench/rolling.py's 0.5 m/s rows)
UPKIE = Path(__file__).resolve().parents[1] / "tests" / "data" / "upkie.toml"  # Upkie's robot file
UPKIE_RUNS = ((0.5, 1.0), (0.8, 1.2), (1.0, 1.5))  # (speed m/s, step edge m) of Upkie's 0.10 m step


def _upkie() -> robot.RobotSpec:
    return robot.resolve(str(UPKIE))


def stand_rows(spec: robot.RobotSpec) -> list[dict]:
    rows = []
    for v in STAND_SPEEDS:
        tr = sim.stand(spec, 0.30, STAND_TIME, speed=v)
        m = metrics.stand_metrics(tr, 0.30, spec, v)
        rows.append({"speed": v, **m.as_dict()})
        print(f"stand {v} m/s: rms {m.speed_rms_error:.4f} m/s, max pitch {m.max_pitch:.3f}, fell {m.fell}")
    return rows


def jump_row(
    spec: robot.RobotSpec, speed: float, sc: scene.Scene, make_plan=None, lib: library.Library | None = None
) -> dict:
    """One jump over the scene's first feature, as ``wheeljump jump`` plans and flies it
    (:func:`wheeljump.scenario.run`; W-JBD plans unless ``make_plan``, the take-off paths of
    ``lib`` if it has them)."""
    c = moving.first_crossing(sc, speed, MARGIN, spec.gravity, spec.wheel.radius)
    assert c is not None
    make_plan = make_plan or (lambda h: plans.wjbd_plan(spec, h))
    f = scenario.run(scenario.Scenario(spec, make_plan, c.clearance, speed, sc, c, library=lib))
    return _row(spec, f.trajectory, f.height, f.speed, f.approach_speed, f.takeoff_x, sc)


def fly_row(
    spec: robot.RobotSpec,
    o: crossing.Overpass,
    sc: scene.Scene,
    plant: robot.RobotSpec | None = None,
    disturbance: Disturbance = Disturbance(),
) -> dict:
    """The planned jump ``o`` (its nominal flight, or flown again by ``plant``)."""
    if plant is None and disturbance == Disturbance():
        tr, run_up = o.trajectory, o.run_up
    else:
        tr, run_up = crossing.fly_over(spec, o, sc, plant, disturbance)
    takeoff_x = None if run_up.push_at is None else o.run.x_at(run_up.push_at)
    return _row(spec, tr, o.crossing.clearance, o.speed, o.approach_speed, takeoff_x, sc)


def _row(
    spec: robot.RobotSpec,
    tr: Trajectory,
    height: float,
    speed: float,
    approach_speed: float,
    takeoff_x: float | None,
    sc: scene.Scene,
) -> dict:
    """A jump's row: its apex ``height`` (m), the roll's and the approach's speeds (m/s), the
    take-off point (m) and the metrics of its trajectory in the scene."""
    m = metrics.jump_metrics(tr, height)
    s = metrics.scene_metrics(tr, spec.wheel.radius)
    ok_edge = 0.0 <= s.edge_clearance <= MARGIN + 0.01
    return {
        "speed": speed,
        "approach_speed": approach_speed,
        "scene": sc.as_dict(),
        "desired_height": height,
        "landed": m.landed,
        "height_error": m.height_error,
        **s.as_dict(),
        "edge_within_margin": bool(ok_edge),
        "speed_after_within_10pct": bool(abs(s.speed_after - speed) <= 0.1 * speed),
        "takeoff_x": takeoff_x,
    }


def _show(name: str, r: dict) -> None:
    approach = "" if r["approach_speed"] == r["speed"] else f" (approach {r['approach_speed']:g} m/s)"
    print(
        f"{name}{approach}: landed {r['landed']} on {r['landed_on']}, hit {r['hit_obstacle']}, "
        f"edge clearance {r['edge_clearance']:.4f} m, speed before {r['speed_before']:.3f} "
        f"after {r['speed_after']:.3f} m/s"
    )


def step_rows(spec: robot.RobotSpec) -> list[dict]:
    rows = []
    for s in STEP_HEIGHTS:
        r = jump_row(spec, 1.0, scene.parse((f"{s}@1.0",)))
        rows.append({"robot": "default", "command": f"jump --speed 1.0 --step {s}@1.0", **r})
        _show(rows[-1]["command"], r)
    for s in SLOW_STEPS:
        cmd = f"jump --speed 0.5 --step {s}@1.25"
        try:
            r = jump_row(spec, 0.5, scene.parse((f"{s}@1.25",)))
        except InputError as e:
            rows.append({"robot": "default", "command": cmd, "speed": 0.5, "refused": str(e)})
            print(f"{cmd}: refused: {e}")
            continue
        rows.append({"robot": "default", "command": cmd, **r})
        _show(cmd, r)
    r = jump_row(spec, 1.5, scene.parse((), ("0.10@1.5:0.10",)))
    rows.append({"robot": "default", "command": "jump --speed 1.5 --obstacle 0.10@1.5:0.10", **r})
    _show(rows[-1]["command"], r)
    upkie = _upkie()
    for v, d in UPKIE_RUNS:
        cmd = f"jump --speed {v} --step 0.10@{d} --robot tests/data/upkie.toml"
        try:
            r = jump_row(upkie, v, scene.parse((f"0.10@{d}",)))
        except InputError as e:  # the planner refuses: no take-off point clears the edge
            rows.append({"robot": "upkie", "command": cmd, "speed": v, "refused": str(e)})
            print(f"{cmd}: refused: {e}")
            continue
        rows.append({"robot": "upkie", "command": cmd, **r})
        _show(cmd, r)
    return rows


def drive_rows(samples: int, seed: int, library_path: str | None = None) -> list[dict]:
    """The step jumps planned for 2 ms drives (W-JBD, and the BOTP plans and rolling runs of
    ``library_path``, a library of that robot), flown by robots whose drives differ."""
    base = robot.RobotSpec()
    spec = replace(base, actuators=replace(base.actuators, motor_delay=NOMINAL_DELAY))
    pert = botp.Settings(ranges=rb.drive_ranges()).perturbation()
    plants = perturbations.robots(spec, pert, samples, seed)
    lib = library.load(library_path, spec) if library_path else None
    train = botp.robots(spec, botp.Settings(ranges=rb.drive_ranges(), robust_samples=ROBUST_TAKEOFF_ROBOTS))
    rows = []
    for s in STEP_HEIGHTS:
        sc = scene.parse((f"{s}@1.0",))
        top = reach.reachable_max(spec)
        methods = [("wjbd", lambda h: plans.wjbd_plan(spec, h), None, top, ())]
        if lib is not None and lib.runs is not None:
            from_lib = (lambda h, lb=lib: plans.botp_plan(spec, lb.params_at(spec, h)), lib.runs)
            methods.append(("library", *from_lib, min(top, lib.range[1]), ()))
        methods += [(f"{m}, robust take-off", plan, grid, t, train) for m, plan, grid, t, _ in methods]
        for method, make_plan, grid, top_m, robots in methods:
            make_run = None if grid is None else (lambda h, _p, g=grid: g.at(h, 1.0))
            c = moving.first_crossing(sc, 1.0, MARGIN, spec.gravity, spec.wheel.radius)
            assert c is not None
            try:  # planned once for all robots, as `wheeljump jump` plans it
                o = crossing.plan_over(spec, make_plan, 1.0, sc, c, top_m, make_run, robots)
            except InputError as e:
                rows.append({"step": s, "method": method, "samples": samples, "refused": str(e)})
                print(f"drives step {s} ({method}): refused: {e}")
                continue
            eps = [fly_row(spec, o, sc, plant, dist) for plant, dist in plants]
            edges = np.array([e["edge_clearance"] for e in eps if math.isfinite(e["edge_clearance"])])
            nominal = metrics.scene_metrics(o.trajectory, spec.wheel.radius)
            row = {
                "step": s,
                "method": method,
                "samples": samples,
                "apex": o.crossing.clearance,  # m, the wheels' apex planned
                "nominal_edge_clearance": nominal.edge_clearance,
                "on_step_share": float(np.mean([_on_top(e) for e in eps])),
                "edge_clearance_median": float(np.median(edges)) if edges.size else math.nan,
                "edge_clearance_min": float(edges.min()) if edges.size else math.nan,
                "edge_clearance_max": float(edges.max()) if edges.size else math.nan,
                "failures": [
                    {
                        "robot": i,
                        "landed_on": e["landed_on"],
                        "hit": e["hit_obstacle"],
                        "edge": e["edge_clearance"],
                    }
                    for i, e in enumerate(eps)
                    if not _on_top(e)
                ],
            }
            rows.append(row)
            print(
                f"drives step {s} ({method}): on the step {100 * row['on_step_share']:.0f} % of {samples}, "
                f"edge clearance median {row['edge_clearance_median']:.4f} [{row['edge_clearance_min']:.4f}, "
                f"{row['edge_clearance_max']:.4f}] m"
            )
    return rows


def speed_effect_rows(path: str) -> list[dict]:
    """The library's BOTP plans (made in place) jumped on flat ground while rolling: the
    height error and energy at each speed, against in place."""
    spec = robot.RobotSpec()
    lib = library.load(path, spec)
    rows = []

    def make_plan(h: float):
        return plans.botp_plan(spec, lib.params_at(spec, h))

    for h in SPEED_EFFECT_HEIGHTS:
        for v in SPEED_EFFECT_SPEEDS:  # in place at 0, else the rolling jump on flat ground
            tr = scenario.run(scenario.Scenario(spec, make_plan, h, v)).trajectory
            m = metrics.jump_metrics(tr, h)
            rows.append(
                {
                    "height": h,
                    "speed": v,
                    "height_error": m.height_error,
                    "energy": m.energy,
                    "landed": m.landed,
                }
            )
        base = rows[-len(SPEED_EFFECT_SPEEDS)]
        print(
            f"speed effect {h} m: "
            + ", ".join(
                f"{r['speed']:g} m/s {100 * r['height_error']:+.3f} % {r['energy']:.2f} J" for r in rows[-4:]
            )
            + f" (in place {base['energy']:.2f} J)"
        )
    return rows


def _on_top(r: dict) -> bool:
    return "refused" not in r and r["landed"] and r["landed_on"] == "step" and not r["hit_obstacle"]


def library_rows(path: str, pairs: int, seed: int) -> dict:
    spec = robot.RobotSpec()
    lib = library.load(path, spec)
    assert lib.runs is not None, "build the library with --speeds"

    def make_plan(h: float):
        return plans.botp_plan(spec, lib.params_at(spec, h))

    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(pairs):
        s = round(float(rng.uniform(*PAIR_STEPS)), 4)
        v = round(float(rng.uniform(*PAIR_SPEEDS)), 3)
        d = round(1.0 + 0.5 * v, 2)  # m: room for the run-up at any of these speeds
        sc = scene.parse((f"{s}@{d}",))
        try:  # as `jump --library`: its plans and take-off paths, its apex within its range
            r = jump_row(spec, v, sc, make_plan, lib)
        except InputError as e:  # the planner refuses: no take-off point clears the edge
            rows.append({"step": s, "distance": d, "speed": v, "refused": str(e)})
            print(f"library step {s}@{d} at {v} m/s: refused: {e}")
            continue
        rows.append({"step": s, "distance": d, **r})
        _show(f"library step {s}@{d} at {v} m/s", r)
    ok = [_on_top(r) for r in rows]
    within = ["refused" not in r and abs(r["edge_clearance"] - MARGIN) <= 0.01 for r in rows]
    return {
        "library": path,
        "pairs": pairs,
        "seed": seed,
        "on_step": int(sum(ok)),
        "edge_within_1cm_of_margin": int(sum(within)),
        "rows": rows,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--library", default=None)
    ap.add_argument("--pairs", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--drives-samples", type=int, default=20)
    ap.add_argument("--drives-library", default=None)
    ap.add_argument("--out", default="bench/results")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    spec = robot.RobotSpec()
    out = {
        "command": "python bench/rolling.py " + " ".join(argv if argv is not None else sys.argv[1:]),
        "machine": platform.platform(),
        "stand": stand_rows(spec),
        "steps": step_rows(spec),
    }
    if args.drives_samples > 0:
        out["drives"] = drive_rows(args.drives_samples, args.seed, args.drives_library)
        out["robust_takeoff_robots"] = ROBUST_TAKEOFF_ROBOTS
    if args.library:
        out["speed_effect"] = speed_effect_rows(args.library)
        out["library"] = library_rows(args.library, args.pairs, args.seed)
    out["seconds"] = time.perf_counter() - t0
    path = Path(args.out) / "rolling.json"
    write_json_atomic(path, out)
    print(f"wrote {path} ({out['seconds']:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
