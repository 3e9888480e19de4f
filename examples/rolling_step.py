"""A rolling jump onto a step: roll at 1 m/s and jump onto a 0.25 m step whose edge is 1 m ahead.

    python examples/rolling_step.py [OUT_DIR]

The planner (in the CLI, `wheeljump jump --speed V --step S@D`) picks the apex and the
take-off point, checks the jump on the nominal robot in the scene, and approaches faster if it
must. Writes OUT_DIR/rolling.json (the jump's metrics) and OUT_DIR/rolling.png (the trajectory's
plot, the step drawn). OUT_DIR defaults to /tmp/wheeljump-examples. About 10 s.

`wheeljump render --speed 1.0 --step 0.25@1.0 --out step.png` draws it as an afterimage.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

WHEELJUMP = [sys.executable, "-m", "wheeljump.cli"]  # the `wheeljump` command of this Python


def main(out_dir: Path) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    csv = out_dir / "rolling.csv"
    jump = subprocess.run(
        [*WHEELJUMP, "jump", "--speed", "1.0", "--step", "0.25@1.0", "--json", "--save-trajectory", str(csv)],
        capture_output=True,
        text=True,
    )
    if jump.returncode != 0:
        sys.exit(jump.stderr.strip())
    m = json.loads(jump.stdout)
    (out_dir / "rolling.json").write_text(json.dumps(m, indent=2))
    print(
        f"landed on the {m['landed_on']}, the wheels {1000 * m['edge_clearance']:.1f} mm above its edge, "
        f"approach {m['approach_speed']:g} m/s, speed {m['speed_before']:.3f} -> {m['speed_after']:.3f} m/s"
    )
    subprocess.run(
        [*WHEELJUMP, "plot", "trajectory", str(csv), "--out", str(out_dir / "rolling.png")], check=True
    )
    print(f"wrote {out_dir / 'rolling.json'} and {out_dir / 'rolling.png'}")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/wheeljump-examples"))
