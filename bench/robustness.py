"""Robustness: W-JBD, nominal BOTP and robust BOTP on perturbed robots.

    python bench/robustness.py [--heights 0.2 0.3 0.4] [--trials 100] [--robust-samples 6]
                               [--samples 500] [--perturb 0.2] [--nominal-delays 0.002 0]
                               [--delay-spread 0.001] [--max-lag 0.004] [--landing soft|hard]
                               [--workers 2] [--out bench/results]

Real drives: for each nominal delay (the spec's ``motor_delay``, which the controller is
designed for), each plant's command delay is drawn uniformly within ``--delay-spread`` of it
(rounded to whole physics steps, clipped at 0) and its torque lag uniformly in
``[0, --max-lag]`` (the controller assumes none), on top of today's model errors at
``--perturb``. The landing success rate counts episodes that landed upright.

Per height: the W-JBD baseline, nominal BOTP (``botp.Settings(trials, seed=0)``) and robust
BOTP (``robust_samples=K``, the same budget, its K training robots on
``robustness.TRAIN_STREAM``), each with its soft landing as ``wheeljump optimize`` ships it
(``botp.optimize_landing``, seed 0; robust BOTP's on its K robots; ``--landing hard``: the
take-off's compliant landing, as this bench measured before), each replayed on the nominal
robot and on the same
``--samples`` perturbed robots (``robustness.robots(..., seed=0)``, the evaluation stream)
at ``--perturb``: median, p95 and worst |height_error|, the bias and spread of the signed
error, the fall rate (episodes that did not land) and the energy; the acceptance check
(robust p95 <= nominal p95 / 2 at a nominal error <= 1 %).

Closed vs open loop at 0.3 m: both BOTP plans with their push cut on the measured body
speed (as shipped) and cut at the nominal robot's cut time (``robustness.open_loop_plan``),
on the same robots.

Why the spread is what it is: a least-squares fit of the signed height error of the nominal
BOTP plan at 0.3 m on each perturbation draw (``sensitivity``: coefficient per unit of the
draw and the standard deviation it contributes), the same for the robust plan, the open-loop
twins and W-JBD, the falls
per motor delay, and the body speed at the take-off cut against the speed at lift-off (the
share of the take-off kinetic energy delivered after the cut, by the release ramp).

Writes ``robustness.json`` to ``--out`` and prints the tables.
"""

from __future__ import annotations

import argparse
import math
import platform
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from wheeljump import botp, metrics, plans, profiles, robot, sim
from wheeljump import robustness as rb
from wheeljump.files import write_json_atomic
from wheeljump.plant import Disturbance

HEIGHTS = (0.2, 0.3, 0.4)  # m
LOOP_HEIGHT = 0.3  # m, closed vs open loop and the sensitivity fit
NOMINAL_DELAYS = (0.002, 0.0)  # s, the spec's motor_delay (what the controller is designed for)
SAMPLES = 500  # perturbed robots per height and plan
MAX_P95, MAX_MEDIAN, MIN_LANDED, MAX_ROBUST_RATIO = 0.03, 0.01, 0.99, 0.7  # acceptance


def draws(spec: robot.RobotSpec, plant: robot.RobotSpec, dist: Disturbance) -> dict:
    """The perturbation of one robot as numbers (relative changes, log factor, steps, stds)."""
    n, q = spec, plant
    rel = lambda a, b: a / b - 1.0  # noqa: E731
    return {
        "body_mass": rel(q.body.mass, n.body.mass),
        "thigh_mass": rel(q.leg.thigh_mass, n.leg.thigh_mass),
        "calf_mass": rel(q.leg.calf_mass, n.leg.calf_mass),
        "knee_motor_mass": rel(q.leg.knee_motor_mass, n.leg.knee_motor_mass),
        "wheel_mass": rel(q.wheel.mass, n.wheel.mass),
        "axle_mass": rel(q.wheel.axle_mass, n.wheel.axle_mass),
        "thigh_length": rel(q.leg.thigh_length, n.leg.thigh_length),
        "calf_length": rel(q.leg.calf_length, n.leg.calf_length),
        "log_knee_damping": math.log(q.actuators.knee_damping / n.actuators.knee_damping),
        "joint_friction": q.actuators.joint_friction - n.actuators.joint_friction,
        "torque_limit": rel(q.actuators.knee_torque_limit, n.actuators.knee_torque_limit),
        "ground_friction": rel(q.ground.friction, n.ground.friction),
        "motor_delay_steps": float(plant.delay_steps + dist.motor_delay_steps),
        "pitch_rate_noise": dist.pitch_rate_noise,
        "accelerometer_noise": dist.accelerometer_noise,
    }


def sensitivity(spec, robot_list, report: rb.Report) -> dict:
    """Least-squares fit of the signed height error on the draws (landed or not)."""
    rows = [draws(spec, *r) for r in robot_list]
    names = list(rows[0])
    x = np.array([[r[k] for k in names] for r in rows])
    e = np.array([m.height_error for m in report.episodes])
    ok = np.isfinite(e)
    a = np.c_[np.ones(ok.sum()), x[ok]]
    coef, *_ = np.linalg.lstsq(a, e[ok], rcond=None)
    resid = e[ok] - a @ coef
    falls = {}
    for steps in sorted({int(v) for v in x[:, names.index("motor_delay_steps")]}):
        sel = x[:, names.index("motor_delay_steps")] == steps
        falls[str(steps)] = {
            "robots": int(sel.sum()),
            "not_landed": int(sum(not m.landed for m, s in zip(report.episodes, sel, strict=True) if s)),
        }
    return {
        "r2": float(1 - resid.var() / e[ok].var()),
        "intercept": float(coef[0]),
        "terms": {
            k: {"coef": float(c), "std_contribution": float(abs(c) * x[ok, i].std())}
            for i, (k, c) in enumerate(zip(names, coef[1:], strict=True))
        },
        "falls_by_motor_delay_steps": falls,
    }


def cut_share(spec, plan, height: float) -> dict:
    """Body speed at the take-off cut and at lift-off on the nominal robot."""
    tr = sim.jump(spec, plan)
    m = metrics.jump_metrics(tr, height)
    t_cut = profiles.cut_time(plan.profile)  # s after push start
    i = int(np.searchsorted(tr.time, tr.events["speed_cut"]))
    v_cut, v_lift = float(tr.body_vz[i]), m.takeoff_speed
    return {
        "cut_time": t_cut,
        "release_end": plan.profile.release_end(),
        "speed_at_cut": v_cut,
        "speed_at_liftoff": v_lift,
        "kinetic_energy_after_cut": 1.0 - (v_cut / v_lift) ** 2,
    }


def row(name: str, rep: rb.Report, extra: dict | None = None) -> dict:
    return {
        "plan": name,
        "nominal_height_error": rep.nominal.height_error,
        "nominal_energy": rep.nominal.energy,
        **rep.summary.as_dict(),
        "episode_errors": [m.height_error for m in rep.episodes],
        "episode_landed": [m.landed for m in rep.episodes],
        **(extra or {}),
    }


def line(r: dict) -> str:
    return (
        f"  {r['plan']:13s} nominal {100 * r['nominal_height_error']:+6.2f} %  "
        f"median {100 * r['median_abs_error']:5.2f} %  p95 {100 * r['p95_abs_error']:5.2f} %  "
        f"worst {100 * r['worst_abs_error']:5.2f} %  landed {100 * (1 - r['fall_rate']):5.1f} %  "
        f"bias {100 * r['mean_error']:+5.2f} %  spread {100 * r['std_error']:5.2f} %  "
        f"energy {r['energy_mean']:5.1f} J"
        + (f"  knee step {r['worst_torque_step']:.2f} N·m/ms" if "worst_torque_step" in r else "")
    )


def acceptance(nom: dict, rob: dict) -> dict:
    """The issue's acceptance at one height: BOTP's spread and landings, robust vs nominal."""
    ratio = rob["p95_abs_error"] / nom["p95_abs_error"]
    checks = {
        "botp_p95_ok": nom["p95_abs_error"] <= MAX_P95,
        "botp_median_ok": nom["median_abs_error"] <= MAX_MEDIAN,
        "botp_landed_ok": 1.0 - nom["fall_rate"] >= MIN_LANDED,
        "robust_ratio_ok": ratio <= MAX_ROBUST_RATIO,
    }
    return {"p95_ratio_robust_vs_nominal": ratio, **checks, "acceptance_met": all(checks.values())}


def at_nominal_delay(spec: robot.RobotSpec, pert: rb.Perturbation, args, url: str) -> dict:
    """Every height and plan for one nominal delay (the spec's ``motor_delay``)."""
    robot_list = rb.robots(spec, pert, args.samples, 0)
    heights, loop = [], {}
    for h in args.heights:
        print(f"{h:.2f} m", flush=True)
        rows = []
        wjbd_plan = plans.wjbd_plan(spec, h)
        rep = rb.evaluate(spec, wjbd_plan, h, pert, args.samples, 0, args.workers)
        rows.append(row("W-JBD", rep))
        print(line(rows[-1]), flush=True)
        if abs(h - LOOP_HEIGHT) < 1e-9:
            loop["W-JBD sensitivity"] = sensitivity(spec, robot_list, rep)
        found = {}
        for name, k in (("BOTP", 0), ("robust BOTP", args.robust_samples)):
            t0 = time.perf_counter()
            settings = botp.Settings(
                trials=args.trials, seed=0, robust_samples=k, perturb=args.perturb, ranges=args.drive_ranges
            )
            res = botp.optimize(spec, h, settings, url)
            params, landing = res.params, "hard"
            if args.landing == "soft":  # as `wheeljump optimize` ships (--robust: on its robots)
                robots = botp.landing_robots(spec, settings)
                soft = botp.optimize_landing(spec, h, res.params, seed=0, robots=robots)
                if soft.params is not None:
                    params, landing = soft.params, "soft"
            t_opt = time.perf_counter() - t0
            plan = plans.botp_plan(spec, params)
            rep = rb.evaluate(spec, plan, h, pert, args.samples, 0, args.workers)
            found[name] = (params, rep)
            extra = {
                "landing": landing,
                "params": params.as_dict(),
                "n_trials": res.n_trials,
                "optimize_wall_time": t_opt,
                "robust_train": res.robust,
            }
            rows.append(row(name, rep, extra))
            print(line(rows[-1]) + f"  ({res.n_trials} trials, {t_opt:.0f} s)", flush=True)
        verdict = acceptance(rows[1], rows[2])
        print(
            f"  BOTP p95 <= 3 %: {verdict['botp_p95_ok']}, median <= 1 %: {verdict['botp_median_ok']}, "
            f"landed >= 99 %: {verdict['botp_landed_ok']}, robust/nominal p95 "
            f"{verdict['p95_ratio_robust_vs_nominal']:.2f} <= 0.7: {verdict['robust_ratio_ok']}",
            flush=True,
        )
        heights.append({"height": h, "rows": rows, **verdict})
        if abs(h - LOOP_HEIGHT) < 1e-9:
            print(f"closed vs open loop at {h:.2f} m", flush=True)
            for name, (params, rep_closed) in found.items():
                plan = plans.botp_plan(spec, params)
                rep_open = rb.evaluate(spec, plan, h, pert, args.samples, 0, args.workers, open_loop=True)
                pair = {
                    "closed": row(f"{name} closed", rep_closed),
                    "open": row(f"{name} open", rep_open, {"cut_time": rep_open.open_loop_cut}),
                    "cut": cut_share(spec, plan, h),
                    "sensitivity": sensitivity(spec, robot_list, rep_closed),
                    "sensitivity_open": sensitivity(spec, robot_list, rep_open),
                }
                loop[name] = pair
                print(line(pair["closed"]), flush=True)
                print(line(pair["open"]), flush=True)
    return {"heights": heights, "closed_vs_open_loop": {"height": LOOP_HEIGHT, **loop}}


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--heights", type=float, nargs="+", default=list(HEIGHTS))
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--robust-samples", type=int, default=botp.DEFAULT_ROBUST_SAMPLES)
    ap.add_argument("--samples", type=int, default=SAMPLES)
    ap.add_argument("--perturb", type=float, default=rb.DEFAULT_SCALE)
    ap.add_argument("--nominal-delays", type=float, nargs="+", default=list(NOMINAL_DELAYS))
    ap.add_argument("--delay-spread", type=float, default=rb.DRIVE_DELAY_SPREAD)
    ap.add_argument("--max-lag", type=float, default=rb.DRIVE_MAX_LAG)
    ap.add_argument("--landing", choices=("soft", "hard"), default="soft")
    ap.add_argument("--workers", type=int, default=rb.default_workers())
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = ap.parse_args(argv)
    t_all = time.perf_counter()
    # The drive ranges are given as they are, whatever --perturb scales the model errors by.
    args.drive_ranges = rb.drive_ranges(args.delay_spread, args.max_lag)
    pert = botp.Settings(perturb=args.perturb, ranges=args.drive_ranges).perturbation()
    by_delay = []
    with tempfile.TemporaryDirectory() as tmp:
        for delay in args.nominal_delays:
            print(f"nominal delay {1000 * delay:g} ms", flush=True)
            base = robot.RobotSpec()
            spec = replace(base, actuators=replace(base.actuators, motor_delay=delay))
            url = f"sqlite:///{Path(tmp) / f'robustness-{delay:g}.db'}"
            by_delay.append({"nominal_delay": delay, **at_nominal_delay(spec, pert, args, url)})
    words = sys.argv[1:] if argv is None else argv
    out = {
        "command": " ".join(["python bench/robustness.py", *words]),
        "machine": f"{platform.node()}, Python {platform.python_version()}",
        "perturb": args.perturb,
        "perturbations": pert.as_dict(),
        "samples": args.samples,
        "trials": args.trials,
        "robust_samples": args.robust_samples,
        "landing": args.landing,
        "nominal_delays": by_delay,
        "wall_time": time.perf_counter() - t_all,
    }
    path = args.out / "robustness.json"
    write_json_atomic(path, out)
    print(f"wrote {path} in {out['wall_time'] / 60:.1f} min")
    return out


if __name__ == "__main__":
    main()
