"""Robot family: stand, W-JBD and BOTP on a seeded family of random robots.

    python bench/robot_family.py [--robots N] [--seed S] [--workers W] [--quick] [--trials 100]

The robots are ``wheeljump.family.generate(N, S)`` (every one a valid spec; see
:mod:`wheeljump.family` for the ranges). For each robot (:func:`robot_row`):

- **check**: ``reach.refusal``, what ``wheeljump robot check`` says up front: a robot whose
  balance cannot be stabilised or that cannot jump is *refused* in one line and goes no
  further (the shares below are over the robots not refused; ``refused`` is their share);
- **stand** at the robot's stance (``leg_range.stance_length``, as ``wheeljump stand`` with
  no --height) for :data:`STAND_TIME` s, with a push of 1 N·s per 7.8 kg (the default
  robot's mass) of the robot's mass at mid-time (``sim.stand``, as ``wheeljump stand --push``
  and bench/real_robots.py): it *stood* when it ran to the end without a fall or a fault
  (``|pitch| < sim.FALL_PITCH``) and was calm over the last :data:`CALM_WINDOW` s (``|pitch|``
  and its rate below the sequencer's ``calm_pitch``, ``calm_pitch_rate``);
- **reach**: ``reach.reachable_max`` (the W-JBD model's top, capped by one simulation of
  the highest push) and the model's top; a robot that cannot clear ``reach.LEAST_CLEARANCE``
  was refused by the check (which says how its top push ended);
- **W-JBD** at ``reach.default_height`` (the middle of the reachable range; ``planning.resolve`` with
  the wjbd method, ``sim.jump``, ``metrics.jump_metrics``): height error and landed;
- **BOTP** on every :data:`BOTP_EVERY`-th robot (index 0, 4, 8, ...) at the same height:
  ``botp.optimize`` with ``--trials`` trials (early stop on), seed ``--seed``, into a
  temporary SQLite file: height error and landed.

Each robot's failures are named in ``reasons`` (fell standing and its largest pitch, no
reach, W-JBD fell or missed, BOTP found no feasible trial, or an exception's one line: every
stage is caught on its own, so one robot's crash stops neither its other stages nor the
bench). Robots run in ``--workers`` spawned processes (``wheeljump.pool``). ``--quick``: 6
robots (unless ``--robots``), no BOTP. Writes ``bench/results/robot_family.json`` (the
settings, the family's refused draws, one row per robot with its spec, the shares) and prints
a table and the shares: the refused share of all robots; of the others, those that stood,
reach, landed the W-JBD jump and
landed it within :data:`WJBD_TOLERANCE`; of the robots BOTP ran on, those whose answer landed
and landed within :data:`BOTP_TOLERANCE`; of the others, those without any failure.

Time per robot (measured on the 2-core VM, Python 3.11, seed 0, 2 workers): without BOTP
0.05-7 s, median about 1.5 s (a robot that falls at once is the quickest; the first robot
of each worker also pays the simulator's first imports, 2 s alone, up to 9 s with two
workers starting at once); BOTP adds 35 s for a study that converges (robot 13
of seed 0: 56 of 100 trials, the early stop) and about as much for one that stops after its
first 20 trials found nothing feasible (robot 4). ``--robots 16`` of seed 0 took 49 s; the
default 40 robots (10 with BOTP, of which the ones that reach) a few minutes.
"""

from __future__ import annotations

import argparse
import math
import platform
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from wheeljump import botp, family, leg_range, metrics, planning, pool, reach, robot, sim, trajectory, wjbd
from wheeljump.controller import ControllerConfig
from wheeljump.errors import InputError
from wheeljump.files import write_json_atomic
from wheeljump.sequencer import JumpTiming

DEFAULT_ROBOTS = 40
QUICK_ROBOTS = 6
STAND_TIME = 5.0  # s, as `wheeljump stand`'s default
PUSH_PER_MASS = 1.0 / robot.DEFAULT_ROBOT.total_mass  # N·s per kg: 1 N·s on the default 7.8 kg robot
CALM_WINDOW = 0.5  # s at the end of the stand that must be calm
BOTP_EVERY = 4  # BOTP on robots 0, 4, 8, ...
TRIALS = 100
WJBD_TOLERANCE = 0.05  # |height error| of a W-JBD jump that hits (as bench/real_robots.py)
BOTP_TOLERANCE = 0.001  # |height error| of a BOTP jump that hits (as bench/real_robots.py)
RESULT = "robot_family.json"  # seed 0's; another seed S writes robot_family_seedS.json


@dataclass(frozen=True)
class Options:
    """What :func:`robot_row` runs on a robot."""

    stand_time: float = STAND_TIME  # s
    jump: bool = True  # the reach and the W-JBD jump
    botp: bool = True  # BOTP on every BOTP_EVERY-th robot
    trials: int = TRIALS
    seed: int = 0  # BOTP's sampler seed


def one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}"


def stand_part(spec: robot.RobotSpec, stand_time: float) -> tuple[dict[str, Any], str | None]:
    """(the stand's figures, why it did not stand or None)."""
    stance = leg_range.stance_length(spec)
    push = PUSH_PER_MASS * spec.total_mass
    tr = sim.stand(spec, stance, stand_time, push)
    m = metrics.stand_metrics(tr, stance, spec)
    timing = JumpTiming()
    last = tr.time >= tr.time[-1] - CALM_WINDOW
    rate = np.gradient(tr.pitch, tr.time) if len(tr.time) > 1 else np.zeros(1)
    end_pitch = float(np.max(np.abs(tr.pitch[last])))
    end_rate = float(np.max(np.abs(rate[last])))
    ran = float(tr.time[-1]) >= stand_time - 2 * tr.timestep
    calm = end_pitch < timing.calm_pitch and end_rate < timing.calm_pitch_rate
    stood = ran and not m.fell and calm
    part = {
        "stance_length": stance,
        "push": push,
        "max_pitch": m.max_pitch,
        "end_pitch": end_pitch,
        "end_pitch_rate": end_rate,
        "end_time": float(tr.time[-1]),
        "height_rms_error": m.height_rms_error,
        "drift": m.drift,
        "stood": stood,
    }
    if stood:
        return part, None
    if tr.diverged is not None:
        return part, f"diverged standing at t = {tr.time[-1]:.2f} s ({tr.diverged})"
    if tr.fell or not ran:
        return part, f"fell standing: max pitch {m.max_pitch:.2f} rad at t = {tr.time[-1]:.2f} s"
    return part, f"not calm after the push: |pitch| {end_pitch:.3f} rad, rate {end_rate:.2f} rad/s at the end"


def where_it_fell(tr: trajectory.Trajectory) -> str:
    """The phase and time of a fall or a fault, relative to the last jump event."""
    t = float(tr.time[-1])
    phase = trajectory.PHASE_NAMES[int(tr.phase[-1])]
    past = [(tr.events[e], e) for e in ("push_start", "liftoff", "touchdown") if e in tr.events]
    since = f", {t - max(past)[0]:.3f} s after {max(past)[1]}" if past else ""
    return f"{'fell' if tr.fell else tr.diverged} in {phase} at t = {t:.2f} s{since}"


def reach_part(spec: robot.RobotSpec) -> tuple[dict[str, Any], None]:
    """(the reachable clearance and the W-JBD model's, m; no failure: a robot without a reach
    is refused by the check before it)."""
    top = reach.reachable_max(spec)
    return {"reach": top, "model_reach": wjbd.model_reach_max(spec, ControllerConfig.tuck_time)}, None


def wjbd_part(spec: robot.RobotSpec, height: float) -> tuple[dict[str, Any], str | None]:
    """(the W-JBD jump's figures at ``height`` m, why it failed or None)."""
    tr = sim.jump(spec, planning.resolve(spec, height, "wjbd"))
    m = metrics.jump_metrics(tr, height)
    part = {"height_error": m.height_error, "landed": m.landed, "wheel_clearance": m.wheel_clearance}
    if tr.fell or tr.diverged is not None:
        return part, f"W-JBD {where_it_fell(tr)}"
    if not m.landed:
        return part, f"W-JBD did not land ({m.failure or 'no landed event'})"
    if abs(m.height_error) > WJBD_TOLERANCE:
        return part, f"W-JBD missed by {100 * m.height_error:+.1f} %"
    return part, None


def botp_part(
    spec: robot.RobotSpec, height: float, trials: int, seed: int
) -> tuple[dict[str, Any], str | None]:
    """(BOTP's answer at ``height`` m, why it failed or None), in a temporary storage."""
    with tempfile.TemporaryDirectory() as tmp:
        url = f"sqlite:///{Path(tmp) / 'family.db'}"
        t0 = time.perf_counter()
        try:
            r = botp.optimize(spec, height, botp.Settings(trials=trials, seed=seed), url)
        except InputError as e:  # a study that stops because its trials fail: none feasible
            failed = {"height_error": None, "landed": False, "wall_time": time.perf_counter() - t0}
            return failed, f"BOTP found none feasible: {one_line(e)}"
    part: dict[str, Any] = {"n_trials": r.n_trials, "wall_time": r.wall_time}
    if r.metrics is None:
        return part | {"height_error": None, "landed": False}, (
            f"BOTP found none feasible in {r.n_trials} trials"
        )
    m = r.metrics
    part |= {"height_error": m.height_error, "landed": m.landed, "trial_of_best": r.trial_of_best}
    if not m.landed:
        return part, f"BOTP's answer did not land ({m.failure or 'no landed event'})"
    if abs(m.height_error) > BOTP_TOLERANCE:
        return part, f"BOTP missed by {100 * m.height_error:+.2f} %"
    return part, None


def robot_row(index: int, spec: robot.RobotSpec, options: Options) -> dict[str, Any]:
    """Stand, reach, W-JBD and (on every BOTP_EVERY-th robot) BOTP on robot ``index``; every
    stage's exception is caught and named in ``reasons``."""
    t0 = time.perf_counter()
    reasons: list[str] = []
    row: dict[str, Any] = {
        "index": index,
        "describe": family.describe(spec),
        "hash": spec.hash(),
        "total_mass": spec.total_mass,
        "refused": None,
        "stood": False,
        "stand": None,
        "reach": None,
        "model_reach": None,
        "height": None,
        "wjbd": None,
        "botp": None,
    }

    def stage(name: str, fn: Any, *args: Any, failed: dict[str, Any] | None = None) -> dict[str, Any] | None:
        """``fn``'s figures (``failed`` if it raised), its reason added to ``reasons``."""
        try:
            part, reason = fn(*args)
        except Exception as e:  # one robot's crash is its reason, not the bench's end
            reasons.append(f"{name}: {one_line(e)}")
            return failed
        if reason is not None:
            reasons.append(reason)
        return part

    row["refused"] = reach.refusal(spec) if options.jump else None
    if row["refused"] is not None:
        reasons.append(f"refused: {row['refused']}")
    else:
        row["stand"] = stage("stand", stand_part, spec, options.stand_time)
        row["stood"] = bool(row["stand"] and row["stand"]["stood"])
    if options.jump and row["refused"] is None:
        part = stage("reach", reach_part, spec)
        if part is not None:
            row["reach"], row["model_reach"] = part["reach"], part["model_reach"]
            row["height"] = reach.default_height(spec)
    if row["height"] is not None:
        missed = {"height_error": None, "landed": False}  # a jump that raised
        row["wjbd"] = stage("W-JBD", wjbd_part, spec, row["height"], failed=missed)
        if options.botp and index % BOTP_EVERY == 0:
            row["botp"] = stage(
                "BOTP", botp_part, spec, row["height"], options.trials, options.seed, failed=missed
            )
    row["reasons"] = reasons
    row["reason"] = "; ".join(reasons) if reasons else None
    row["wall_time"] = time.perf_counter() - t0
    row["spec"] = robot.to_dict(spec)
    return row


def _landed_within(part: dict[str, Any] | None, tolerance: float) -> bool:
    return bool(
        part
        and part["landed"]
        and part["height_error"] is not None
        and abs(part["height_error"]) <= tolerance
    )


def shares(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Shares of the robots that stood, reach, landed and hit (BOTP's over its robots)."""
    kept = [r for r in rows if r["refused"] is None]
    n = len(kept)
    botp_rows = [r for r in kept if r["botp"] is not None]

    def share(count: int, of: int) -> float | None:
        return count / of if of else None

    return {
        "robots": len(rows),
        "refused": share(len(rows) - n, len(rows)),
        "checked": n,
        "stood": share(sum(r["stood"] for r in kept), n),
        "reach": share(sum(r["height"] is not None for r in kept), n),
        "wjbd_landed": share(sum(bool(r["wjbd"] and r["wjbd"]["landed"]) for r in kept), n),
        "wjbd_within_tolerance": share(sum(_landed_within(r["wjbd"], WJBD_TOLERANCE) for r in kept), n),
        "botp_robots": len(botp_rows),
        "botp_landed": share(sum(bool(r["botp"]["landed"]) for r in botp_rows), len(botp_rows)),
        "botp_within_tolerance": share(
            sum(_landed_within(r["botp"], BOTP_TOLERANCE) for r in botp_rows), len(botp_rows)
        ),
        "no_failure": share(sum(not r["reasons"] for r in kept), n),
    }


def _pct(x: float | None, digits: int = 1) -> str:
    return "-" if x is None or not math.isfinite(x) else f"{100 * x:+.{digits}f} %"


def _cell(part: dict[str, Any] | None, digits: int) -> str:
    if part is None:
        return "-"
    return f"{_pct(part['height_error'], digits)} {'landed' if part['landed'] else 'NOT landed'}"


REASON_WIDTH = 140  # characters of the reasons the table prints (the JSON keeps them whole)


def print_table(rows: list[dict[str, Any]], summary: dict[str, Any]) -> None:
    print("\n| # | robot | stood | reach (m) | W-JBD | BOTP | reasons |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        top = "-" if r["reach"] is None else f"{r['reach']:.3f}"
        print(
            f"| {r['index']} | {r['describe']} | {'yes' if r['stood'] else 'NO'} | {top} | "
            f"{_cell(r['wjbd'], 1)} | {_cell(r['botp'], 2)} | {(r['reason'] or '')[:REASON_WIDTH]} |"
        )
    print()
    for key, value in summary.items():
        text = value if isinstance(value, int) or value is None else f"{100 * value:.0f} %"
        print(f"{key}: {text}")


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--robots", type=int, default=None, help=f"default {DEFAULT_ROBOTS}, --quick {QUICK_ROBOTS}"
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--quick", action="store_true", help="a smoke run: 6 robots, no BOTP")
    ap.add_argument("--trials", type=int, default=TRIALS)
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = ap.parse_args(argv)
    n = args.robots if args.robots is not None else (QUICK_ROBOTS if args.quick else DEFAULT_ROBOTS)
    workers = pool.check_workers(args.workers)
    options = Options(botp=not args.quick, trials=args.trials, seed=args.seed)
    t_start = time.perf_counter()
    drawn = family.draw_family(n, args.seed)
    jobs = [(i, spec, options) for i, spec in enumerate(drawn.robots)]
    rows = []
    if workers == 1:
        results: Any = (robot_row(*job) for job in jobs)
    else:
        results = pool.imap(robot_row, jobs, workers, ordered=False)
    for row in results:
        rows.append(row)
        print(
            f"[{len(rows)}/{n}] robot {row['index']} ({row['wall_time']:.1f} s): {row['describe']}: "
            + (row["reason"] or "ok"),
            flush=True,
        )
    rows.sort(key=lambda r: r["index"])
    summary = shares(rows)
    print_table(rows, summary)
    wall = time.perf_counter() - t_start
    out = {
        "command": f"python bench/robot_family.py --robots {n} --seed {args.seed} --workers {workers}"
        + (" --quick" if args.quick else f" --trials {args.trials}"),
        "machine": f"{platform.node()}, Python {platform.python_version()}",
        "wall_time": wall,
        "settings": {
            "robots": n,
            "seed": args.seed,
            "workers": workers,
            "quick": args.quick,
            "stand_time": options.stand_time,
            "push_per_mass": PUSH_PER_MASS,
            "calm_window": CALM_WINDOW,
            "share": reach.DEFAULT_SHARE,
            "botp": options.botp,
            "botp_every": BOTP_EVERY,
            "trials": options.trials,
            "wjbd_tolerance": WJBD_TOLERANCE,
            "botp_tolerance": BOTP_TOLERANCE,
        },
        "family": {"redraws": sum(drawn.redraws), "reasons": drawn.reasons},
        "shares": summary,
        "robot_wall_time": {
            "median": float(np.median([r["wall_time"] for r in rows])) if rows else None,
            "max": max((r["wall_time"] for r in rows), default=None),
        },
        "rows": rows,
    }
    path = args.out / (RESULT if args.seed == 0 else f"robot_family_seed{args.seed}.json")
    write_json_atomic(path, out)
    print(f"\n{wall:.0f} s -> {path}")
    return out


if __name__ == "__main__":
    main()
