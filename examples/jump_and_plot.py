"""A jump and its plot: the W-JBD plan of a 0.3 m jump, one MuJoCo episode, its metrics.

    python examples/jump_and_plot.py [OUT_DIR]

Writes OUT_DIR/jump.png (heights, knee torque and angle over time, phases shaded) and
OUT_DIR/jump.csv (the trajectory: `wheeljump plot trajectory` draws it again). OUT_DIR defaults
to /tmp/wheeljump-examples. A few seconds.
"""

from __future__ import annotations

import sys
from pathlib import Path

import wheeljump as wj

HEIGHT = 0.3  # m, the wheel clearance asked


def main(out_dir: Path) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    robot = wj.DEFAULT_ROBOT  # wj.load_robot("my_robot.toml") for yours
    plan = wj.wjbd_plan(robot, HEIGHT)
    trajectory = wj.jump(robot, plan)
    m = wj.jump_metrics(trajectory, HEIGHT)
    print(
        f"W-JBD at {HEIGHT} m: clearance {m.wheel_clearance:.4f} m ({100 * m.height_error:+.2f} %), "
        f"knee energy {m.energy:.1f} J, largest knee torque step {m.max_torque_step:.1f} N·m/ms, "
        f"landed {m.landed}"
    )
    print("events (s):", {name: round(t, 3) for name, t in trajectory.events.items()})
    trajectory.save(out_dir / "jump.csv")
    wj.plot_trajectory(trajectory, out_dir / "jump.png")
    print(f"wrote {out_dir / 'jump.png'} and {out_dir / 'jump.csv'}")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/wheeljump-examples"))
