"""A jump parameter library: BOTP at a few heights, then a jump to a height between them.

    python examples/library.py [OUT_DIR] [TRIALS]

Builds the library of the default robot at 0.25 and 0.30 m (TRIALS, default 12, BOTP trials per
height, the studies in OUT_DIR/library-studies.db; calibrated between the heights) into
OUT_DIR/library.json, then jumps to 0.275 m with the plan interpolated from it: no new search.
OUT_DIR defaults to /tmp/wheeljump-examples. About 20 s.

`wheeljump library build --heights 0.20:0.50:0.05 --out lib.json` builds a whole range (with
soft landings) and `wheeljump library check lib.json` jumps every 2.5 mm of it.
"""

from __future__ import annotations

import sys
from pathlib import Path

import wheeljump as wj

GRID = [0.25, 0.30]  # m, the heights BOTP optimizes
BETWEEN = 0.275  # m, a height the library interpolates


def main(out_dir: Path, trials: int) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    robot = wj.DEFAULT_ROBOT
    path = out_dir / "library.json"
    storage = f"sqlite:///{out_dir / 'library-studies.db'}"
    library, interrupted = wj.build_library(robot, GRID, wj.BotpSettings(trials=trials), storage, path)
    if interrupted:
        sys.exit("interrupted: the same command resumes the build")
    print(f"library of {len(library.entries)} heights, {library.simulations} simulations -> {path}")
    plan = wj.resolve_plan(robot, BETWEEN, library=path)
    m = wj.jump_metrics(wj.jump(robot, plan), BETWEEN)
    print(
        f"jump to {BETWEEN} m from the library: height error {100 * m.height_error:+.3f} %, landed {m.landed}"
    )


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/wheeljump-examples")
    main(out, int(sys.argv[2]) if len(sys.argv) > 2 else 12)
