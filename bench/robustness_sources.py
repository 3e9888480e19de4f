"""Where BOTP's spread over perturbed robots comes from: one group of model errors at a time.

    python bench/robustness_sources.py [--heights 0.3 0.4] [--samples 200] [--trials 100]
                                       [--workers 2] [--out bench/results]

The default robot designed for a nominal 2 ms drive delay, BOTP's take-off at each height
(``botp.optimize``, seed 0), replayed on ``--samples`` perturbed robots (the evaluation
stream of ``bench/robustness.py``, seed 0) with every range of its real-drive setting
(``all``), then with one group of ranges only, the rest at the nominal robot: the masses,
the link lengths, the knees' damping and the joints' friction, the torque limits and the
ground's friction, the sensor noise, the drives (delay within 1 ms of the nominal, a torque
lag of 0-4 ms). Per group: median, p95 and worst |height error|, the mean (bias) and the
standard deviation of the error. The robust BOTP acceptance (its p95 <= 0.7 x BOTP's) asks
one plan for all robots to take out a spread that a group alone, varying from robot to
robot, puts there: this shows how much each one does.

Writes ``robustness_sources.json`` to ``--out`` and prints the table.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from dataclasses import fields, replace
from pathlib import Path

from wheeljump import botp, plans, pool, robot
from wheeljump import robustness as rb
from wheeljump.files import write_json_atomic

HEIGHTS = (0.3, 0.4)  # m
NOMINAL_DELAY = 0.002  # s, the spec's motor_delay (as bench/robustness.py's nominal 2 ms)
# group -> the Perturbation fields it keeps (the others set to the nominal robot)
GROUPS: dict[str, tuple[str, ...]] = {
    "masses": ("body_mass", "leg_mass"),
    "links": ("link_length",),
    "damping and friction": ("knee_damping", "joint_friction"),
    "torque limits and ground": ("torque_limit", "ground_friction"),
    "sensor noise": ("pitch_rate_noise", "accelerometer_noise"),
    "drives": ("motor_delay", "torque_time_constant"),
}


def group_perturbation(pert: rb.Perturbation, keep: tuple[str, ...]) -> rb.Perturbation:
    """``pert`` with only the fields ``keep`` left as they are, the rest at the nominal robot
    (its ranges at scale 0)."""
    nominal = pert.scaled(0.0)
    return replace(pert, **{f.name: getattr(nominal, f.name) for f in fields(pert) if f.name not in keep})


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--heights", type=float, nargs="+", default=list(HEIGHTS))
    ap.add_argument("--samples", type=int, default=200)
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--workers", type=int, default=rb.default_workers())
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = ap.parse_args(argv)
    pool.check_workers(args.workers)
    t0 = time.perf_counter()
    base = robot.RobotSpec()
    spec = replace(base, actuators=replace(base.actuators, motor_delay=NOMINAL_DELAY))
    full = botp.Settings(ranges=rb.drive_ranges()).perturbation()
    groups = {"all": full} | {name: group_perturbation(full, keep) for name, keep in GROUPS.items()}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        url = f"sqlite:///{Path(tmp) / 'studies.db'}"
        for h in args.heights:
            res = botp.optimize(spec, h, botp.Settings(trials=args.trials, seed=0), url)
            if res.params is None:
                print(f"{h:.2f} m: no feasible BOTP plan", flush=True)
                continue
            plan = plans.botp_plan(spec, res.params)
            print(f"{h:.2f} m (BOTP, tuck {res.params.tuck_length:.3f} m)", flush=True)
            for name, pert in groups.items():
                s = rb.evaluate(spec, plan, h, pert, args.samples, 0, args.workers).summary
                rows.append({"height": h, "group": name, "summary": s.as_dict(), "ranges": pert.as_dict()})
                print(
                    f"  {name:26s} median {100 * s.median_abs_error:4.2f} %  "
                    f"p95 {100 * s.p95_abs_error:4.2f} %  worst {100 * s.worst_abs_error:4.2f} %  "
                    f"bias {100 * s.mean_error:+5.2f} %  "
                    f"std {100 * s.std_error:4.2f} %  knee step {s.worst_torque_step:.2f} N·m/ms",
                    flush=True,
                )
    out = {
        "command": "python bench/robustness_sources.py " + " ".join(sys.argv[1:] if argv is None else argv),
        "samples": args.samples,
        "trials": args.trials,
        "nominal_delay": NOMINAL_DELAY,
        "rows": rows,
        "wall_time": time.perf_counter() - t0,
        "machine": {"python": platform.python_version(), "cores": os.cpu_count(), "load": os.getloadavg()},
    }
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "robustness_sources.json"
    write_json_atomic(path, out)
    print(f"wrote {path} in {out['wall_time'] / 60:.1f} min")
    return 0


if __name__ == "__main__":
    sys.exit(main())
