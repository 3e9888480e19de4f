"""BOTP against the baselines at 0.20, 0.30, 0.40 m, and trials to 0.5 % over seeds.

    python bench/botp_acceptance.py [--trials 100] [--seeds 5]

For each height: the W-JBD (virtual spring) and velocity baselines, and BOTP
(``wheeljump optimize`` defaults, seed 0, budget ``--trials``): height error,
energy, push-off energy, max torque step, landed, trials; the energy ratios
BOTP/W-JBD and BOTP/velocity. Then ``trials_to_tolerance`` (first trial with
|height_error| <= 0.5 %) at 0.30 m for seeds 0..seeds-1, and its median.

Writes bench/results/botp_acceptance.json and prints the tables.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import tempfile
from pathlib import Path

from wheeljump import botp, metrics, plans, robot, sim
from wheeljump.files import write_json_atomic

HEIGHTS = (0.2, 0.3, 0.4)  # m


def baseline(spec, height: float, method: str) -> metrics.JumpMetrics:
    plan = plans.wjbd_plan(spec, height) if method == "wjbd" else plans.velocity_plan(spec, height)
    return metrics.jump_metrics(sim.jump(spec, plan), height)


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results")
    args = ap.parse_args(argv)
    spec = robot.RobotSpec()
    rows, seeds = [], []
    with tempfile.TemporaryDirectory() as tmp:
        url = f"sqlite:///{Path(tmp) / 'acceptance.db'}"
        for h in HEIGHTS:
            w, v = baseline(spec, h, "wjbd"), baseline(spec, h, "velocity")
            r = botp.optimize(spec, h, botp.Settings(trials=args.trials, seed=0), url)
            m = r.metrics
            rows.append(
                {
                    "height": h,
                    "botp": m.as_dict(),
                    "wjbd": w.as_dict(),
                    "velocity": v.as_dict(),
                    "n_trials": r.n_trials,
                    "trial_of_best": r.trial_of_best,
                    "trials_to_tolerance": r.trials_to_tolerance,
                    "wall_time": r.wall_time,
                    "energy_vs_wjbd": m.energy / w.energy,
                    "energy_vs_velocity": m.energy / v.energy,
                    "params": r.params.as_dict(),
                }
            )
            print(
                f"{h:.2f} m  BOTP {100 * m.height_error:+.3f} %  {m.energy:5.1f} J "
                f"(push-off {m.pushoff_energy:4.1f})  step {m.max_torque_step:.2f} N·m/ms  "
                f"landed {m.landed}  trials {r.n_trials} (best #{r.trial_of_best})  | "
                f"W-JBD {100 * w.height_error:+.2f} % {w.energy:5.1f} J step "
                f"{w.max_torque_step:.1f} | velocity {100 * v.height_error:+.2f} % "
                f"{v.energy:5.1f} J | energy ratio vs W-JBD {m.energy / w.energy:.2f}, "
                f"vs velocity {m.energy / v.energy:.2f}",
                flush=True,
            )
        for seed in range(args.seeds):
            r = botp.optimize(
                spec, 0.3, botp.Settings(trials=args.trials, seed=seed), url, name=f"seed{seed}"
            )
            seeds.append(
                {
                    "seed": seed,
                    "trials_to_tolerance": r.trials_to_tolerance,
                    "n_trials": r.n_trials,
                    "height_error": r.metrics.height_error,
                    "energy": r.metrics.energy,
                }
            )
            print(
                f"0.30 m seed {seed}: trials_to_tolerance {r.trials_to_tolerance}, "
                f"error {100 * r.metrics.height_error:+.3f} %, energy {r.metrics.energy:.1f} J, "
                f"{r.n_trials} trials",
                flush=True,
            )
    ttt = [s["trials_to_tolerance"] for s in seeds if s["trials_to_tolerance"] is not None]
    median = statistics.median(ttt) if len(ttt) == len(seeds) else None
    jumps = [row[k] for row in rows for k in ("botp", "wjbd", "velocity")]
    worst = metrics.worst_estimates(jumps)
    print(metrics.describe_estimates(worst))
    out = {
        "command": f"python bench/botp_acceptance.py --trials {args.trials} --seeds {args.seeds}",
        "machine": f"{platform.node()}, Python {platform.python_version()}",
        "worst_estimates": worst,
        "heights": rows,
        "seeds_at_0.3": seeds,
        "median_trials_to_tolerance": median,
    }
    path = args.out / "botp_acceptance.json"
    write_json_atomic(path, out)
    print(f"median trials_to_tolerance at 0.30 m over {args.seeds} seeds: {median} -> {path}")
    return out


if __name__ == "__main__":
    main()
