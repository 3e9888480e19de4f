"""Wall time of a 100-trial BOTP optimisation, split into simulation and optimizer.

    python bench/botp_time.py [--trials 100] [--height 0.3] [--seed 0]

Runs ``botp.optimize`` on the default robot with the early stop off (so all trials
run) into a fresh SQLite file, as ``wheeljump optimize`` does. "simulation" is the
time inside the objective (the W-JBD speed solve and the MuJoCo episode); the rest
of the wall time is the optimizer's: GP fitting and acquisition, storage, callbacks,
and the final replay of the best plan.

Writes bench/results/botp_time.json and prints a summary.
"""

from __future__ import annotations

import argparse
import platform
import tempfile
import time
from pathlib import Path

from wheeljump import botp, robot
from wheeljump.files import write_json_atomic


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--height", type=float, default=0.3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = ap.parse_args(argv)
    spec = robot.RobotSpec()
    with tempfile.TemporaryDirectory() as tmp:
        url = f"sqlite:///{Path(tmp) / 'bench.db'}"
        t0 = time.perf_counter()
        res = botp.optimize(
            spec, args.height, botp.Settings(trials=args.trials, seed=args.seed, patience=0), url
        )
        wall = time.perf_counter() - t0
    out = {
        "command": f"python bench/botp_time.py --trials {args.trials} --height {args.height} "
        f"--seed {args.seed}",
        "machine": f"{platform.node()} {platform.processor() or platform.machine()}, "
        f"Python {platform.python_version()}",
        "trials": res.n_trials,
        "wall_time_s": wall,
        "simulation_s": res.simulation_time,
        "optimizer_s": wall - res.simulation_time,
        "simulation_per_trial_ms": 1000 * res.simulation_time / res.n_trials,
        "optimizer_per_trial_ms": 1000 * (wall - res.simulation_time) / res.n_trials,
        "best_height_error": res.metrics.height_error,
        "best_energy_J": res.metrics.energy,
        "trial_of_best": res.trial_of_best,
        "trials_to_tolerance": res.trials_to_tolerance,
    }
    path = args.out / "botp_time.json"
    write_json_atomic(path, out)
    print(
        f"{res.n_trials} trials in {wall:.1f} s: simulation {res.simulation_time:.1f} s "
        f"({out['simulation_per_trial_ms']:.0f} ms/trial), optimizer "
        f"{out['optimizer_s']:.1f} s ({out['optimizer_per_trial_ms']:.0f} ms/trial); best "
        f"error {100 * res.metrics.height_error:+.3f} %, energy {res.metrics.energy:.1f} J "
        f"-> {path}"
    )
    return out


if __name__ == "__main__":
    main()
