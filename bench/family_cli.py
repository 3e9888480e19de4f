"""The CLI with no --height on a family of robots: `stand`, `jump --method wjbd`, `optimize`.

    python bench/family_cli.py [--robots 100] [--seed 0] [--trials 3] [--workers 2]

For each robot of ``wheeljump.family.generate(N, S)`` written to a TOML file, ``wheeljump
robot check`` first: a robot it refuses must exit 2 with one line on stderr (no traceback)
and is not run further. Every other robot runs ``wheeljump stand --duration 2``, ``wheeljump
jump --method wjbd`` and ``wheeljump optimize --trials T --landing hard`` (a short study and
no landing study: this checks that the commands run with the robot's own defaults, not what
BOTP finds), each with no
``--height`` and ``--json``. A command *ran* when it exited 0 (done, its JSON result on stdout)
or 3 (it ran and failed: the robot fell, which the robot family bench counts, or a study found
nothing feasible in its few trials); exit 2 is a refusal, which must be one line. Writes
``bench/results/family_cli.json`` (per robot each command's exit code and its stderr's last
line) and prints the counts.
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from wheeljump import family, pool, robot
from wheeljump.files import write_json_atomic

RESULT = "family_cli.json"
TIMEOUT = 900.0  # s per command


def run(args: list[str]) -> dict[str, Any]:
    """One CLI command: its exit code, whether it printed JSON, its stderr's lines."""
    done = subprocess.run(
        [sys.executable, "-m", "wheeljump.cli", *args], capture_output=True, text=True, timeout=TIMEOUT
    )
    try:
        json.loads(done.stdout)
        printed = True
    except ValueError:
        printed = False
    lines = done.stderr.strip().splitlines()
    return {
        "code": done.returncode,
        "json": printed,
        "stderr_lines": len(lines),
        "traceback": "Traceback" in done.stderr,
        "last": lines[-1] if lines else "",
    }


def robot_commands(index: int, spec: robot.RobotSpec, trials: int) -> dict[str, Any]:
    """``robot check``, then (if it passes) stand, jump and optimize, all with no --height."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "robot.toml"
        path.write_text(robot.dumps(spec))
        rob = ["--robot", str(path)]
        row: dict[str, Any] = {"index": index, "check": run(["robot", "check", *rob, "--json"])}
        if row["check"]["code"] != 0:
            return row
        row["stand"] = run(["stand", *rob, "--duration", "2", "--json"])
        row["jump"] = run(["jump", *rob, "--method", "wjbd", "--json"])
        storage = f"sqlite:///{Path(tmp) / 'studies.db'}"
        opt = ["optimize", *rob, "--trials", str(trials), "--landing", "hard", "--storage", storage, "--json"]
        row["optimize"] = run(opt)
        return row


def ran(part: dict[str, Any]) -> bool:
    """It ran: done (0, with its JSON result) or ran and failed (3: the robot fell, or a study
    found nothing feasible in its trials), with no traceback."""
    done = part["code"] == 0 and part["json"]
    return (done or part["code"] == 3) and not part["traceback"]


def refused_in_one_line(part: dict[str, Any]) -> bool:
    return part["code"] == 2 and part["stderr_lines"] == 1 and not part["traceback"]


def main(argv: list[str] | None = None) -> dict[str, Any]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--trials", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    jobs = [(i, spec, args.trials) for i, spec in enumerate(family.generate(args.robots, args.seed))]
    rows = sorted(
        pool.imap(robot_commands, jobs, pool.check_workers(args.workers), ordered=False),
        key=lambda r: r["index"],
    )
    checked = [r for r in rows if r["check"]["code"] == 0]
    commands = ("stand", "jump", "optimize")
    counts = {
        "robots": len(rows),
        "refused": len(rows) - len(checked),
        "refused_in_one_line": sum(refused_in_one_line(r["check"]) for r in rows if r["check"]["code"] != 0),
        **{f"{cmd}_ran": sum(ran(r[cmd]) for r in checked) for cmd in commands},
        **{f"{cmd}_refused": sum(r[cmd]["code"] == 2 for r in checked) for cmd in commands},
        "tracebacks": sum(p["traceback"] for r in rows for k, p in r.items() if isinstance(p, dict)),
    }
    for key, value in counts.items():
        print(f"{key}: {value}")
    out = {
        "command": f"python bench/family_cli.py --robots {args.robots} --seed {args.seed} "
        f"--trials {args.trials} --workers {args.workers}",
        "machine": f"{platform.node()}, Python {platform.python_version()}",
        "wall_time": time.perf_counter() - t0,
        "counts": counts,
        "rows": rows,
    }
    write_json_atomic(args.out / RESULT, out)
    print(f"{out['wall_time']:.0f} s -> {args.out / RESULT}")
    return out


if __name__ == "__main__":
    main()
