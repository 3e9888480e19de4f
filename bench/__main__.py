"""Run the benchmarks, write JSON to bench/results/ and the summary to BENCHMARKS.md.

    python -m bench [--quick] [--only NAME ...] [--summary]

NAME is one of ``episodes`` (simulation speed, bench/episode_time.py), ``optimizers``
(BOTP against its peers, bench/optimizers.py), ``accuracy`` (W-JBD against BOTP per
height, bench/botp_acceptance.py) and ``botp_time`` (one 100-trial BOTP run split into
simulation and optimizer, bench/botp_time.py). ``--quick`` runs smaller versions of all
(<= 10 minutes on a 2-core machine) into bench/results/quick/; ``--summary`` only rewrites
BENCHMARKS.md from the stored JSON. Run from the repository root.
"""

from __future__ import annotations

import argparse
import datetime
import importlib
import json
import os
import platform
import sys
import time
from pathlib import Path

from wheeljump.files import write_json_atomic

HERE = Path(__file__).parent
RESULTS = HERE / "results"
QUICK = RESULTS / "quick"
# name -> (module, arguments of the full run, arguments of the quick run)
BENCHES: dict[str, tuple[str, list[str], list[str]]] = {
    "episodes": ("episode_time", [], ["--repeats", "5", "--growth", "50", "--parallel", "20"]),
    "optimizers": ("optimizers", [], ["--heights", "0.3", "--seeds", "1"]),
    "accuracy": ("botp_acceptance", [], ["--trials", "60", "--seeds", "1"]),
    "botp_time": ("botp_time", [], ["--trials", "50"]),
}


def machine() -> dict:
    """What the figures ran on: CPU, cores, memory, platform and library versions."""
    from importlib import metadata

    cpu = next(
        (
            line.split(":", 1)[1].strip()
            for line in _read("/proc/cpuinfo").splitlines()
            if line.startswith("model name")
        ),
        platform.processor() or platform.machine(),
    )
    mem = next(
        (
            int(line.split()[1]) / 2**20
            for line in _read("/proc/meminfo").splitlines()
            if line.startswith("MemTotal")
        ),
        None,
    )
    libs = {}
    for name in ("mujoco", "numpy", "optuna", "torch", "scikit-learn", "cmaes"):
        try:
            libs[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "memory_gib": mem,
        "node": platform.node(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "libraries": libs,
    }


def _read(path: str) -> str:
    try:
        return Path(path).read_text()
    except OSError:
        return ""


def run(names: list[str], quick: bool, argv: list[str]) -> dict:
    out_dir = QUICK if quick else RESULTS
    log_path = out_dir / "run.json"
    log = json.loads(log_path.read_text()) if log_path.exists() else {}
    command = "python -m bench " + " ".join(argv) if argv else "python -m bench"
    t_all = time.perf_counter()
    for name in names:
        module, full, small = BENCHES[name]
        args = (small if quick else full) + ["--out", str(out_dir)]
        print(f"== {name}: bench/{module}.py {' '.join(args)}", flush=True)
        t0 = time.perf_counter()
        importlib.import_module(f"bench.{module}").main(args)
        log[name] = {
            "command": command,
            "script": f"python bench/{module}.py " + " ".join(small if quick else full),
            "seconds": time.perf_counter() - t0,
            "finished": datetime.datetime.now().isoformat(timespec="seconds"),
        }
        write_json_atomic(log_path, log)
    if len(names) == len(BENCHES):
        log["all"] = {
            "command": command,
            "seconds": time.perf_counter() - t_all,
            "finished": datetime.datetime.now().isoformat(timespec="seconds"),
        }
    log["machine"] = machine()
    write_json_atomic(log_path, log)
    return log


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(prog="python -m bench", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller runs (<= 10 min) into results/quick")
    ap.add_argument(
        "--only",
        nargs="+",
        choices=list(BENCHES),
        metavar="NAME",
        help=f"run only these ({', '.join(BENCHES)})",
    )
    ap.add_argument("--summary", action="store_true", help="only rewrite BENCHMARKS.md")
    args = ap.parse_args(argv)
    if not args.summary:
        run(args.only or list(BENCHES), args.quick, argv)
    from bench import summary

    path = HERE.parent / "BENCHMARKS.md"
    summary.write(path, RESULTS, QUICK)
    print(f"-> {path}")


if __name__ == "__main__":
    main()
