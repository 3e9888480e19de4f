"""Known drive delay: the default robot with a command delay and a torque lag in its spec.

    python bench/known_delay.py [--trials 100] [--cases 0:0,2:0,5:0,10:0,0:4,2:4]

For each case ``DELAY_MS:LAG_MS`` a robot TOML with ``[actuators] motor_delay`` and
``torque_time_constant`` is written to a temporary directory, and the CLI runs, as a
user would:

- ``wheeljump stand --height 0.3 --push 1 --robot R --json`` (accepted: not fallen,
  steady pitch <= 0.02 rad),
- ``wheeljump jump --height H --method wjbd --robot R --json`` at 0.2 / 0.3 / 0.4 m
  (accepted: landed; the height errors are reported),
- ``wheeljump optimize --height 0.3 --trials N --robot R --out PLAN`` then
  ``wheeljump jump --height 0.3 --method botp --plan PLAN --robot R --json``
  (accepted: |height error| <= 0.1 % and landed).

The controller is designed for the spec's delay and lag (:mod:`wheeljump.controller`);
the plant's drives have the same values. For comparison, ``unaware`` holds the same
W-JBD jumps with a controller made for the robot without delay (the drives still run
the PD loops; only the plant has the delay and lag: ``sim.jump(default, plan,
plant=delayed)``). ``balance_methods`` compares the delay-aware balance designs
(:class:`wheeljump.balance.BalanceConfig` ``delay_compensation``: the discrete LQR on
the delay-augmented model, the LQR on the model-predicted state, and none) standing
at 0.3 m with a 1 and a 3 N·s push, over longer delays and lags. Writes
bench/results/known_delay.json and prints the tables.
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from wheeljump import balance, metrics, plans, robot, sim
from wheeljump.controller import ControllerConfig
from wheeljump.files import write_json_atomic

HEIGHTS = (0.2, 0.3, 0.4)  # m, W-JBD jumps
BOTP_HEIGHT = 0.3  # m
STEADY_PITCH = 0.02  # rad, accepted steady pitch of the stand
BOTP_TOLERANCE = 0.001  # accepted |height error| of BOTP (0.1 %)
DEFAULT_CASES = "0:0,2:0,5:0,10:0,0:4,2:4"  # motor_delay ms : torque_time_constant ms
# (motor_delay ms, torque_time_constant ms) of the balance comparison
BALANCE_CASES = ((5, 0), (10, 0), (20, 0), (30, 0), (50, 0), (0, 4), (10, 10), (20, 20))
BALANCE_METHODS = ("augmented", "predictor", "none")
PUSHES = (1.0, 3.0)  # N·s


def delayed(delay_ms: float, lag_ms: float) -> robot.RobotSpec:
    """The default robot with a command delay and a torque lag (ms) in its spec."""
    base = robot.RobotSpec()
    return replace(
        base,
        actuators=replace(base.actuators, motor_delay=delay_ms / 1000, torque_time_constant=lag_ms / 1000),
    )


def balance_methods() -> list[dict]:
    """Stands (0.3 m, 5 s, a push at mid-time) of each delay-compensation design."""
    rows = []
    for delay_ms, lag_ms in BALANCE_CASES:
        spec = delayed(delay_ms, lag_ms)
        row: dict = {"motor_delay": delay_ms / 1000, "torque_time_constant": lag_ms / 1000}
        for method in BALANCE_METHODS:
            cfg = ControllerConfig(balance=balance.BalanceConfig(delay_compensation=method))
            row[method] = {
                f"{push:g}": metrics.stand_metrics(sim.stand(spec, 0.3, 5.0, push, cfg), 0.3, spec).as_dict()
                for push in PUSHES
            }
        rows.append(row)
    return rows


def balance_table(rows: list[dict]) -> str:
    head = " | ".join(f"{m}: push {' / '.join(f'{p:g}' for p in PUSHES)} N·s" for m in BALANCE_METHODS)
    lines = [f"| delay ms | lag ms | {head} |", "|" + " --- |" * (2 + len(BALANCE_METHODS))]
    for r in rows:
        cells = []
        for m in BALANCE_METHODS:
            cells.append(
                " / ".join(
                    "FELL" if v["fell"] else f"{v['max_pitch']:.3f} ({v['steady_pitch']:.4f})"
                    for v in r[m].values()
                )
            )
        lines.append(
            f"| {1000 * r['motor_delay']:g} | {1000 * r['torque_time_constant']:g} | {' | '.join(cells)} |"
        )
    return "\n".join(lines)


def cli(*args: str) -> tuple[dict | None, int, float]:
    """Run ``wheeljump ARGS``: (the parsed --json output or None, exit code, wall time s)."""
    t0 = time.perf_counter()
    entry = "import sys; from wheeljump.cli import main; sys.argv[0] = 'wheeljump'; main()"
    p = subprocess.run([sys.executable, "-c", entry, *args], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    try:
        out = json.loads(p.stdout) if "--json" in args else None
    except json.JSONDecodeError:
        out = None
    if p.returncode not in (0, 3):  # 3: the robot fell or the simulation diverged
        print(f"  {' '.join(args)} -> exit {p.returncode}: {p.stderr.strip()[-300:]}", file=sys.stderr)
    return out, p.returncode, wall


def command(*args: str) -> str:
    """The command line as a user types it (the temporary robot file shown as ROBOT.toml)."""
    return "wheeljump " + " ".join("ROBOT.toml" if a.endswith(".toml") else a for a in args)


def run_case(delay_ms: float, lag_ms: float, trials: int, tmp: Path) -> dict:
    spec = delayed(delay_ms, lag_ms)
    name = f"d{delay_ms:g}ms_T{lag_ms:g}ms"
    rfile = tmp / f"{name}.toml"
    rfile.write_text(robot.dumps(spec))
    r = str(rfile)
    row: dict = {
        "motor_delay": delay_ms / 1000,
        "torque_time_constant": lag_ms / 1000,
        "robot_hash": spec.hash(),
    }
    args = ("stand", "--height", "0.3", "--push", "1", "--robot", r, "--json")
    out, code, _ = cli(*args)
    row["stand"] = {"command": command(*args), "exit": code, "metrics": out}
    row["stand_ok"] = bool(out and not out["fell"] and out["steady_pitch"] <= STEADY_PITCH)
    row["wjbd"] = {}
    for h in HEIGHTS:
        args = ("jump", "--height", f"{h:g}", "--method", "wjbd", "--robot", r, "--json")
        out, code, _ = cli(*args)
        row["wjbd"][f"{h:g}"] = {"command": command(*args), "exit": code, "metrics": out}
    nominal = robot.RobotSpec()
    row["unaware"] = {
        f"{h:g}": metrics.jump_metrics(
            sim.jump(nominal, plans.wjbd_plan(nominal, h), plant=spec), h
        ).as_dict()
        for h in HEIGHTS
    }
    row["wjbd_ok"] = all(v["metrics"] and v["metrics"]["landed"] for v in row["wjbd"].values())
    plan = tmp / f"{name}_plan.json"
    url = f"sqlite:///{tmp / (name + '.db')}"
    args = ("optimize", "--height", f"{BOTP_HEIGHT:g}", "--trials", str(trials), "--robot", r)
    out, code, wall = cli(*args, "--storage", url, "--out", str(plan), "--json")
    row["optimize"] = {
        "command": command(*args, "--storage", "sqlite:///TMP.db", "--out", "PLAN"),
        "exit": code,
        "wall_time": wall,
        "result": out,
    }
    args = (
        "jump",
        "--height",
        f"{BOTP_HEIGHT:g}",
        "--method",
        "botp",
        "--plan",
        str(plan),
        "--robot",
        r,
        "--json",
    )
    out, code, _ = cli(*args) if plan.exists() else (None, -1, 0.0)
    row["botp"] = {"command": command(*args).replace(str(plan), "PLAN"), "exit": code, "metrics": out}
    row["botp_ok"] = bool(out and out["landed"] and abs(out["height_error"]) <= BOTP_TOLERANCE)
    return row


def table(rows: list[dict]) -> str:
    lines = [
        "| delay ms | lag ms | stand: fell, steady pitch rad | W-JBD 0.2 / 0.3 / 0.4 m: error %, landed "
        "| BOTP 0.3 m: error %, landed, recontacts, trials (best at) "
        "| W-JBD, controller unaware of the delay |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        st = r["stand"]["metrics"] or {}
        stand = f"{st.get('fell')}, {st.get('steady_pitch', float('nan')):.4f}"
        jumps = []
        for h in HEIGHTS:
            m = r["wjbd"][f"{h:g}"]["metrics"] or {}
            jumps.append(
                f"{100 * m.get('height_error', float('nan')):+.2f} {'L' if m.get('landed') else 'NOT LANDED'}"
            )
        b = r["botp"]["metrics"] or {}
        o = r["optimize"]["result"] or {}
        botp = (
            f"{100 * b.get('height_error', float('nan')):+.3f}, {b.get('landed')}, {b.get('recontacts')}, "
            f"{o.get('n_trials')} ({o.get('trial_of_best')})"
        )
        unaware = " / ".join(
            f"{100 * m['height_error']:+.2f} {'L' if m['landed'] else 'NOT LANDED'}"
            for m in r["unaware"].values()
        )
        lines.append(
            f"| {1000 * r['motor_delay']:g} | {1000 * r['torque_time_constant']:g} | {stand} | "
            f"{' / '.join(jumps)} | {botp} | {unaware} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--cases", default=DEFAULT_CASES, help="DELAY_MS:LAG_MS,...")
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = ap.parse_args(argv)
    t_all = time.perf_counter()
    cases = [tuple(float(v) for v in c.split(":")) for c in args.cases.split(",")]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for delay_ms, lag_ms in cases:
            t0 = time.perf_counter()
            rows.append(run_case(delay_ms, lag_ms, args.trials, Path(tmp)))
            print(
                f"case {delay_ms:g} ms / {lag_ms:g} ms done in {time.perf_counter() - t0:.0f} s", flush=True
            )
    methods = balance_methods()
    words = sys.argv[1:] if argv is None else argv
    doc = {
        "command": " ".join(["python bench/known_delay.py", *words]),
        "what": "known drive delay: stand, W-JBD and BOTP on the default robot with motor_delay / "
        "torque_time_constant in its spec",
        "trials": args.trials,
        "accepted": {
            "stand": f"not fallen, steady pitch <= {STEADY_PITCH} rad",
            "wjbd": "landed at 0.2 / 0.3 / 0.4 m",
            "botp": f"|height error| <= {100 * BOTP_TOLERANCE:g} % and landed",
        },
        "machine": {"python": platform.python_version(), "platform": platform.platform()},
        "cases": rows,
        "balance_methods": methods,
        "balance_methods_cells": "max pitch rad (steady pitch rad) per push, or FELL",
        "all_accepted": all(r["stand_ok"] and r["wjbd_ok"] and r["botp_ok"] for r in rows),
        "wall_time": time.perf_counter() - t_all,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    write_json_atomic(args.out / "known_delay.json", doc)
    print(table(rows))
    print()
    print(balance_table(methods))
    return doc


if __name__ == "__main__":
    main()
