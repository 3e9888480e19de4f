"""Your robot from its URDF: import Upkie's, look at the spec, and jump it.

    python examples/import_urdf.py [OUT_DIR] [MODEL.urdf]

Lumps MODEL.urdf (default: Upkie's, upkie_description v2.2.0, in tests/data/) into a robot file
with `wheeljump robot import` (it prints what it lumped, locked and dropped), loads it, and
jumps it with the W-JBD plan at half its reachable clearance. Writes OUT_DIR/robot.toml
(every command takes `--robot OUT_DIR/robot.toml`). OUT_DIR defaults to
/tmp/wheeljump-examples. About 10 s.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import wheeljump as wj

UPKIE_URDF = Path(__file__).resolve().parents[1] / "tests" / "data" / "upkie_description" / "upkie.urdf"
LEAST_CLEARANCE = 0.05  # m, the lowest jump worth planning


def main(out_dir: Path, model: Path) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    toml = out_dir / "robot.toml"
    subprocess.run(
        [sys.executable, "-m", "wheeljump.cli", "robot", "import", str(model), "--out", str(toml)], check=True
    )
    robot = wj.load_robot(toml)
    top = wj.reachable_max(robot)
    height = round((LEAST_CLEARANCE + top) / 2, 3)
    print(
        f"{model.name}: {robot.total_mass:.2f} kg, legs {robot.leg.thigh_length:.3f} + "
        f"{robot.leg.calf_length:.3f} m, wheels {robot.wheel.radius:.3f} m; reachable clearance up to "
        f"{top:.3f} m"
    )
    m = wj.jump_metrics(wj.jump(robot, wj.wjbd_plan(robot, height)), height)
    print(f"W-JBD at {height} m: height error {100 * m.height_error:+.2f} %, landed {m.landed}")
    print(f"wrote {toml}")


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/wheeljump-examples")
    main(out, Path(sys.argv[2]) if len(sys.argv) > 2 else UPKIE_URDF)
