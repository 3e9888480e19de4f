"""A BOTP study: Bayesian optimization of a smooth take-off for a 0.3 m jump, kept in SQLite.

    python examples/botp_study.py [OUT_DIR] [TRIALS]

Runs TRIALS (default 12) trials of BOTP (Optuna's GP sampler, warm-started from the W-JBD
model) into the study file OUT_DIR/studies.db, jumps the best plan and writes it to
OUT_DIR/plan.json (`wheeljump jump --method botp --plan OUT_DIR/plan.json` jumps it again). The
same command again continues the study (`join`: created, or joined if it is there). OUT_DIR defaults to
/tmp/wheeljump-examples. About 10 s for 12 trials.

`wheeljump optimize --height 0.3` does the same with 100 trials, then also optimizes the
plan's soft landing.
"""

from __future__ import annotations

import sys
from pathlib import Path

import wheeljump as wj

HEIGHT = 0.3  # m, the wheel clearance asked


def main(out_dir: Path, trials: int) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    robot = wj.DEFAULT_ROBOT
    storage = f"sqlite:///{out_dir / 'studies.db'}"
    result = wj.optimize(
        robot, HEIGHT, wj.BotpSettings(trials=trials, seed=0), storage_url=storage, join=True
    )
    m = wj.jump_metrics(wj.jump(robot, wj.botp_plan(robot, result.params)), HEIGHT)
    print(
        f"BOTP, {result.n_trials} trials (best at trial {result.trial_of_best}): height error "
        f"{100 * m.height_error:+.3f} %, knee energy {m.energy:.1f} J, largest knee torque step "
        f"{m.max_torque_step:.2f} N·m/ms; study {result.study!r} in {storage}"
    )
    wj.save_plan(out_dir / "plan.json", robot, HEIGHT, result.params)
    print(f"wrote {out_dir / 'plan.json'}")


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/wheeljump-examples")
    main(out, int(sys.argv[2]) if len(sys.argv) > 2 else 12)
