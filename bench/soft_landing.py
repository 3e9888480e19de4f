"""Soft landing: the hard (compliant) landing of BOTP's take-off against the BOTP-optimized soft one.

    python bench/soft_landing.py [--robots default upkie tita] [--trials 100]
                                 [--landing-trials N] [--drives-samples 0] [--workers 2]
                                 [--landing-robust-samples 24] [--out bench/results]

Per robot and height (the default robot at 0.2, 0.3, 0.4 and 0.5 m; a robot file at 50 %
of its reachable clearance range): ``botp.optimize`` of the take-off (``--trials``, seed 0),
then ``botp.optimize_landing`` of its landing (``--landing-trials``; default botp's, 30 for
a nominal study and 45 for a robust one). Reports the landing's
peak ground force in body weights, bounces, the steepest landing knee-torque step
(N·m/ms), the settle time (touchdown to landed) and the height error of both, and the
acceptance check: soft landed, peak <= 4 BW at 0.2-0.4 m and <= 5 BW above, no bounce,
torque step <= 2 N·m/ms, settle <= 1 s, take-off error <= 0.1 % (on the robot files, as the
issue asks there: landed, peak <= 5 BW).
With ``--drives-samples N`` it also replays, on the default robot at 0.2-0.4 m designed
for a nominal 2 ms drive delay, the hard and the soft plan on the N perturbed robots of
``bench/robustness.py`` (its real-drive ranges): landing success (landed upright) and the
p95 landing peak force against the nominal one (acceptance: >= 99 %, <= 1.5 x). The soft
landing of those rows comes from a robust landing study (``--landing-robust-samples`` K
drive-perturbed robots per trial, the training stream, seed 0; 0: a nominal study); its
nominal figures (peak, bounces, torque step, settle) are recorded with the row.
Writes ``soft_landing.json`` to ``--out`` and prints the table.
"""

from __future__ import annotations

import argparse
import platform
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from wheeljump import botp, plans, reach, robot
from wheeljump import robustness as rb
from wheeljump.botp._landing import LANDING_ROBUST_TRIALS
from wheeljump.botp._settings import LANDING_ROBUST_SAMPLES
from wheeljump.files import write_json_atomic

DEFAULT_HEIGHTS = (0.2, 0.3, 0.4, 0.5)  # m
ROBOTS_DIR = Path(__file__).resolve().parents[1] / "tests" / "data"  # upkie.toml, tita.toml
MIN_HEIGHT = 0.05  # m, the least jump (reach.LEAST_CLEARANCE)


def spec_and_heights(name: str) -> tuple[robot.RobotSpec, list[float]]:
    if name == "default":
        return robot.RobotSpec(), list(DEFAULT_HEIGHTS)
    path = Path(name) if Path(name).suffix == ".toml" else ROBOTS_DIR / f"{name}.toml"
    spec = robot.load(path)
    top = reach.reachable_max(spec)
    return spec, [round(MIN_HEIGHT + 0.5 * (top - MIN_HEIGHT), 3)]


def acceptance(robot_name: str, height: float, soft: dict) -> bool:
    """The issue's acceptance: on the default robot landed, <= 4 BW at 0.2-0.4 m and <= 5 BW
    above, no bounce, knee step <= 2 N·m/ms, settle <= 1 s, take-off error <= 0.1 %; on a
    robot file (at 50 % of its range) "landed, peak <= 5 BW" (the rest is reported)."""
    if robot_name != "default":
        return bool(soft["landed"] and soft["landing_peak_force_bw"] <= 5.0)
    cap = 4.0 if height <= 0.4 + 1e-9 else 5.0
    return bool(
        soft["landed"]
        and soft["landing_peak_force_bw"] <= cap
        and soft["landing_bounces"] == 0
        and soft["landing_torque_step"] <= 2.0
        and soft["settle_time"] <= 1.0
        and abs(soft["height_error"]) <= 0.001
    )


KEYS = (
    "landed",
    "landing_peak_force_bw",
    "landing_bounces",
    "landing_torque_step",
    "settle_time",
    "height_error",
)


DRIVE_HEIGHTS = (0.2, 0.3, 0.4)  # m
NOMINAL_DELAY = 0.002  # s, the spec's motor_delay of the drives replay


def on_drives(args, url: str) -> list[dict]:
    """Hard and soft landings of the default robot on perturbed robots with real drives."""
    base = robot.RobotSpec()
    spec = replace(base, actuators=replace(base.actuators, motor_delay=NOMINAL_DELAY))
    pert = botp.Settings(ranges=rb.drive_ranges()).perturbation()
    rows = []
    for h in DRIVE_HEIGHTS:
        res = botp.optimize(spec, h, botp.Settings(trials=args.trials, seed=0), url)
        if res.params is None:
            continue
        k = args.landing_robust_samples
        training = botp.robots(spec, botp.Settings(robust_samples=k, ranges=rb.drive_ranges(), seed=0))
        lr = botp.optimize_landing(spec, h, res.params, args.landing_trials, seed=0, robots=training)
        row: dict = {"height": h, "landing_robust_samples": k}
        if lr.params is not None and lr.metrics is not None:
            row["soft_params"] = lr.params.as_dict()
            row["soft_nominal"] = {key: getattr(lr.metrics, key) for key in KEYS}
        for name, p in (("hard", res.params), ("soft", lr.params)):
            if p is None:
                continue
            rep = rb.evaluate(spec, plans.botp_plan(spec, p), h, pert, args.drives_samples, 0, args.workers)
            peaks = np.array([m.landing_peak_force_bw for m in rep.episodes if m.landed])
            row[name] = {
                "nominal_peak_bw": rep.nominal.landing_peak_force_bw,
                "landed": float(np.mean([m.landed for m in rep.episodes])),
                "p95_peak_bw": float(np.percentile(peaks, 95)) if peaks.size else float("nan"),
                "p95_abs_error": rep.summary.p95_abs_error,
            }
        soft = row.get("soft")
        row["acceptance_met"] = bool(
            soft and soft["landed"] >= 0.99 and soft["p95_peak_bw"] <= 1.5 * soft["nominal_peak_bw"]
        )
        rows.append(row)
        for name in ("hard", "soft"):
            if name in row:
                r = row[name]
                print(
                    f"drives {h:.2f} m {name}: landed {100 * r['landed']:.1f} %, peak nominal "
                    f"{r['nominal_peak_bw']:.2f} BW, p95 {r['p95_peak_bw']:.2f} BW, p95 |error| "
                    f"{100 * r['p95_abs_error']:.2f} %",
                    flush=True,
                )
    return rows


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", nargs="+", default=["default", "upkie", "tita"])
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--landing-trials", type=int, default=None, help="default: botp's for the study")
    ap.add_argument("--drives-samples", type=int, default=0)
    ap.add_argument("--workers", type=int, default=rb.default_workers())
    ap.add_argument("--landing-robust-samples", type=int, default=LANDING_ROBUST_SAMPLES)
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = ap.parse_args(argv)
    t_all = time.perf_counter()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        url = f"sqlite:///{Path(tmp) / 'soft.db'}"
        for name in args.robots:
            spec, heights = spec_and_heights(name)
            for h in heights:
                res = botp.optimize(spec, h, botp.Settings(trials=args.trials, seed=0), url)
                if res.params is None or res.metrics is None:
                    print(f"{name} {h:.3f} m: no feasible take-off in {res.n_trials} trials", flush=True)
                    rows.append({"robot": name, "height": h, "takeoff_feasible": False})
                    continue
                t0 = time.perf_counter()
                lr = botp.optimize_landing(spec, h, res.params, args.landing_trials, seed=0)
                hard = {k: getattr(res.metrics, k) for k in KEYS}
                soft = None if lr.metrics is None else {k: getattr(lr.metrics, k) for k in KEYS}
                row = {
                    "robot": name,
                    "height": h,
                    "hard": hard,
                    "soft": soft,
                    "soft_params": None if lr.params is None else lr.params.as_dict(),
                    "landing_trials": lr.n_trials,
                    "landing_wall_time": time.perf_counter() - t0,
                    "acceptance_met": soft is not None and acceptance(name, h, soft),
                }
                rows.append(row)
                shown = (
                    "no feasible soft landing"
                    if soft is None
                    else (
                        f"soft {soft['landing_peak_force_bw']:.2f} BW, bounces {soft['landing_bounces']}, "
                        f"step {soft['landing_torque_step']:.2f} N·m/ms, settle {soft['settle_time']:.2f} s, "
                        f"error {100 * soft['height_error']:+.3f} %"
                    )
                )
                print(
                    f"{name:8s} {h:.3f} m: hard {hard['landing_peak_force_bw']:.2f} BW, step "
                    f"{hard['landing_torque_step']:.2f}, settle {hard['settle_time']:.2f} s"
                    f" | {shown} | {'met' if row['acceptance_met'] else 'not met'}",
                    flush=True,
                )
        drives = on_drives(args, url) if args.drives_samples > 0 else []
    words = sys.argv[1:] if argv is None else argv
    out = {
        "command": " ".join(["python bench/soft_landing.py", *words]),
        "machine": f"{platform.node()}, Python {platform.python_version()}",
        "trials": args.trials,
        "landing_trials": args.landing_trials or botp.LANDING_TRIALS,
        "landing_robust_trials": args.landing_trials or LANDING_ROBUST_TRIALS,
        "rows": rows,
        "drives": {"samples": args.drives_samples, "rows": drives},
        "wall_time": time.perf_counter() - t_all,
    }
    path = args.out / "soft_landing.json"
    write_json_atomic(path, out)
    print(f"wrote {path} in {out['wall_time'] / 60:.1f} min")
    return out


if __name__ == "__main__":
    main()
