"""Real robots: stand, W-JBD and BOTP on the default robot, Upkie, TITA and one of another build.

    python bench/real_robots.py [--quick | --full] [--trials 100] [--seed 0]

For each robot (the default robot, ``tests/data/upkie.toml``, ``tests/data/tita.toml``
-- the files of ``../shared/robots/`` -- and :data:`OTHER_BUILD`, a 15 kg robot of
0.30 m links, 0.12 m wheels and a 20 rad/s joint speed limit):

- ``stand`` at the stance length (``wheeljump robot show``'s) for :data:`STAND_TIME` s
  with a push of 1 N·s per 7.8 kg of the robot's mass at mid-time: fell or not;
- at 25, 50 and 75 % of its reachable clearance range (0.05 m to ``reach.reachable_max``,
  as ``wheeljump robot show`` prints it): the W-JBD jump (landed, height error, where it
  fell) and,
  with ``--full`` at all three heights or with ``--quick`` (the default) at 50 % only,
  a BOTP study of ``--trials`` trials (seed ``--seed``, early stop on; height error,
  landed, largest knee command step, trials to 0.5 %).

Whatever cannot run is named in one line (the error a command would print), never a
traceback. One process; writes ``bench/results/real_robots.json`` and prints a table
with the acceptance checks (stand: no fall; W-JBD: landed within 5 %; BOTP: landed
within 0.1 %, knee commands within the slew limit).
"""

from __future__ import annotations

import argparse
import platform
import tempfile
import time
from pathlib import Path
from typing import Any

from wheeljump import botp, metrics, plans, reach, robot, sim, trajectory
from wheeljump.cli._robot import derived_quantities
from wheeljump.errors import InputError
from wheeljump.files import write_json_atomic

DATA = Path(__file__).resolve().parents[1] / "tests" / "data"
# A robot of another build: 15 kg, 0.30 m links, 0.12 m wheels, a 20 rad/s joint speed limit;
# torques scaled from the default robot's by m g L (legs) and m g r (wheels).
OTHER_BUILD: dict[str, dict[str, Any]] = {
    "body": {"mass": 9.2, "size": [0.25, 0.30, 0.25]},
    "leg": {
        "thigh_length": 0.30,
        "calf_length": 0.30,
        "thigh_mass": 0.6,
        "calf_mass": 0.4,
        "knee_motor_mass": 0.6,
        "hip_spacing": 0.36,
        "min_length": 0.15,
    },
    "wheel": {"radius": 0.12, "width": 0.05, "mass": 1.1, "axle_mass": 0.2},
    "actuators": {
        "hip_torque_limit": 90.0,
        "knee_torque_limit": 90.0,
        "wheel_torque_limit": 20.0,
        "joint_speed_limit": 20.0,
    },
}
SHARES = (0.25, 0.50, 0.75)  # of the reachable clearance range
LEAST_CLEARANCE = reach.LEAST_CLEARANCE  # m, the least jump
PUSH_PER_MASS = 1.0 / 7.8  # N·s per kg: 1 N·s on the default 7.8 kg robot
STAND_TIME = 5.0  # s, as `wheeljump stand`'s default
WJBD_TOLERANCE = 0.05  # |height error| of an accepted W-JBD jump
BOTP_TOLERANCE = 0.001  # |height error| of an accepted BOTP jump
SLEW_LIMIT = plans.SMOOTH_TORQUE_RATE / 1000.0  # N·m per ms, BOTP's knee command slew limit


def robots() -> dict[str, robot.RobotSpec]:
    return {
        "default": robot.RobotSpec(),
        "upkie": robot.load(DATA / "upkie.toml"),
        "tita": robot.load(DATA / "tita.toml"),
        "other build": robot.from_dict(OTHER_BUILD),
    }


def one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}"


def where_it_fell(tr: trajectory.Trajectory) -> str | None:
    """The phase and time (s) of a fall or a fault, relative to the last jump event."""
    if not (tr.fell or tr.diverged):
        return None
    t = float(tr.time[-1])
    phase = trajectory.PHASE_NAMES[int(tr.phase[-1])]
    past = [(tr.events[e], e) for e in ("push_start", "liftoff", "touchdown") if e in tr.events]
    since = f", {t - max(past)[0]:.3f} s after {max(past)[1]}" if past else ""
    return f"{'fell' if tr.fell else tr.diverged} in {phase} at t = {t:.3f} s{since}"


def stand_row(spec: robot.RobotSpec) -> dict[str, Any]:
    stance = derived_quantities(spec)["stance_length"]
    push = PUSH_PER_MASS * spec.total_mass
    try:
        tr = sim.stand(spec, stance, STAND_TIME, push)
    except InputError as e:
        return {"stance_length": stance, "push": push, "error": one_line(e), "ok": False}
    m = metrics.stand_metrics(tr, stance, spec)
    return {
        "stance_length": stance,
        "push": push,
        **m.as_dict(),
        "failure": where_it_fell(tr),
        "ok": not m.fell and not tr.diverged,
    }


def wjbd_row(spec: robot.RobotSpec, height: float) -> dict[str, Any]:
    try:
        tr = sim.jump(spec, plans.wjbd_plan(spec, height))
    except InputError as e:
        return {"error": one_line(e), "ok": False}
    m = metrics.jump_metrics(tr, height)
    return {
        **m.as_dict(),
        "fell_where": where_it_fell(tr),
        "ok": m.landed and abs(m.height_error) <= WJBD_TOLERANCE,
    }


def botp_row(spec: robot.RobotSpec, height: float, trials: int, seed: int, url: str) -> dict[str, Any]:
    t0 = time.perf_counter()
    try:
        r = botp.optimize(spec, height, botp.Settings(trials=trials, seed=seed), url)
    except InputError as e:  # a study that stops (its trials fail): its one line
        return {"error": one_line(e), "wall_time": time.perf_counter() - t0, "ok": False}
    if r.metrics is None or r.params is None:
        return {
            "error": f"no feasible trial in {r.n_trials} finished trials",
            "n_trials": r.n_trials,
            "wall_time": r.wall_time,
            "ok": False,
        }
    m = r.metrics
    return {
        **m.as_dict(),
        "params": r.params.as_dict(),
        "n_trials": r.n_trials,
        "trial_of_best": r.trial_of_best,
        "trials_to_tolerance": r.trials_to_tolerance,
        "wall_time": r.wall_time,
        "ok": m.landed and abs(m.height_error) <= BOTP_TOLERANCE and m.max_torque_step <= SLEW_LIMIT + 1e-6,
    }


def heights_of(spec: robot.RobotSpec) -> tuple[float, list[float]]:
    """(reachable_max, the clearances at SHARES of the range), m, rounded to mm."""
    top = reach.reachable_max(spec)
    return top, [round(LEAST_CLEARANCE + s * (top - LEAST_CLEARANCE), 3) for s in SHARES]


def _pct(x: float | None, digits: int) -> str:
    return "-" if x is None else f"{100 * x:+.{digits}f} %"


def _cell_wjbd(w: dict[str, Any]) -> str:
    if "error" in w:
        return w["error"]
    text = f"{_pct(w['height_error'], 2)}, {'landed' if w['landed'] else 'not landed'}"
    return text + (f" ({w['fell_where']})" if w["fell_where"] else "")


def _cell_botp(b: dict[str, Any] | None) -> str:
    if b is None:
        return "(--full)"
    if "error" in b:
        return b["error"]
    return (
        f"{_pct(b['height_error'], 3)}, {'landed' if b['landed'] else 'not landed'}, "
        f"step {b['max_torque_step']:.2f}, to 0.5 %: {b['trials_to_tolerance']}, {b['n_trials']} trials"
    )


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true", help="BOTP at 50 %% of the range only (default)")
    mode.add_argument("--full", action="store_true", help="BOTP at 25, 50 and 75 %% of the range")
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = ap.parse_args(argv)
    botp_shares = SHARES if args.full else (0.50,)
    t_start = time.perf_counter()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        url = f"sqlite:///{Path(tmp) / 'real_robots.db'}"
        for name, spec in robots().items():
            top, heights = heights_of(spec)
            st = stand_row(spec)
            print(
                f"{name}: {spec.total_mass:.2f} kg, reachable {LEAST_CLEARANCE:.2f}-{top:.3f} m; stand at "
                f"{st['stance_length']:.3f} m, push {st['push']:.2f} N·s: "
                + ("no fall" if st["ok"] else st.get("error") or st.get("failure") or "fell"),
                flush=True,
            )
            for share, h in zip(SHARES, heights, strict=True):
                w = wjbd_row(spec, h)
                b = botp_row(spec, h, args.trials, args.seed, url) if share in botp_shares else None
                rows.append({"robot": name, "share": share, "height": h, "wjbd": w, "botp": b})
                print(
                    f"  {100 * share:.0f} % = {h:.3f} m  W-JBD {_cell_wjbd(w)}  |  BOTP {_cell_botp(b)}",
                    flush=True,
                )
            rows.append({"robot": name, "stand": st, "reachable_max": top, "total_mass": spec.total_mass})
    stands = [r for r in rows if "stand" in r]
    jumps = [r for r in rows if "stand" not in r]
    print()
    print("| robot | stand + push | H (m) | W-JBD | ok | BOTP | ok |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for s in stands:
        for r in (j for j in jumps if j["robot"] == s["robot"]):
            b = r["botp"]
            print(
                f"| {r['robot']} | {'no fall' if s['stand']['ok'] else 'FELL'} | {r['height']:.3f} | "
                f"{_cell_wjbd(r['wjbd'])} | {'yes' if r['wjbd']['ok'] else 'NO'} | {_cell_botp(b)} | "
                f"{'-' if b is None else ('yes' if b['ok'] else 'NO')} |"
            )
    flown = [j[k] for j in jumps for k in ("wjbd", "botp") if j[k] is not None]
    worst = metrics.worst_estimates(flown)
    print(metrics.describe_estimates(worst))
    out = {
        "worst_estimates": worst,
        "command": "python bench/real_robots.py "
        + ("--full" if args.full else "--quick")
        + f" --trials {args.trials} --seed {args.seed}",
        "machine": f"{platform.node()}, Python {platform.python_version()}",
        "wall_time": time.perf_counter() - t_start,
        "other_build": OTHER_BUILD,
        "robots": stands,
        "jumps": jumps,
    }
    path = args.out / "real_robots.json"
    write_json_atomic(path, out)
    print(f"\n{time.perf_counter() - t_start:.0f} s -> {path}")
    return out


if __name__ == "__main__":
    main()
