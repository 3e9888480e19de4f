"""The jump library checked densely: continuation against independent per-height studies.

    python bench/library_dense.py [--heights 0.20:0.50:0.05] [--step 0.0025] [--trials 100]
                                  [--modes continuation independent] [--out bench/results]

For each mode, builds the library of the default robot over ``--heights`` (BOTP per grid
height, default settings, a temporary storage; ``continuation``: each height warm-started
from its neighbour's optimum and kept near its posture, :func:`wheeljump.library.build`),
then jumps at every ``--step`` m over its range with interpolated plans
(:func:`wheeljump.library.check`). Writes ``library_dense.json`` to ``--out``: per mode the
trials per height, the build's total simulations, the grid entries and the check's summary
(median, p95 and worst |height error|, landed, re-contacts, the energy's largest fall with
height) and rows.
"""

from __future__ import annotations

import argparse
import platform
import sys
import tempfile
import time
from pathlib import Path

from wheeljump import botp, library, robot
from wheeljump.botp._settings import DEFAULT_TRIALS
from wheeljump.files import write_json_atomic


def run_mode(mode: str, heights: list[float], step: float, trials: int, tmp: str) -> dict:
    spec = robot.RobotSpec()
    t0 = time.perf_counter()
    lib, interrupted = library.build(
        spec,
        heights,
        botp.Settings(trials=trials),
        f"sqlite:///{tmp}/{mode}.db",
        Path(tmp) / f"{mode}.json",
        continuation=mode == "continuation",
    )
    build_s = time.perf_counter() - t0
    assert not interrupted, "the build was interrupted"
    rows = library.check(spec, lib, library.dense_heights(lib, step))
    return {
        "trials_per_height": {f"{e.height:.3f}": e.n_trials for e in lib.entries},
        "mean_trials_per_height": sum(e.n_trials for e in lib.entries) / len(lib.entries),
        "simulations": lib.simulations,
        "build_time": build_s,
        "entries": [e.as_dict() for e in lib.entries],
        "calibration": [list(c) for c in lib.calibration],
        "summary": library.summary(rows),
        "rows": rows,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--heights", default="0.20:0.50:0.05")
    ap.add_argument("--step", type=float, default=library.CHECK_STEP)
    ap.add_argument("--trials", type=int, default=DEFAULT_TRIALS)
    ap.add_argument("--modes", nargs="+", default=["continuation", "independent"])
    ap.add_argument("--out", default="bench/results")
    a = ap.parse_args(argv)
    heights = library.parse_heights(a.heights)
    t0 = time.perf_counter()
    modes = {}
    with tempfile.TemporaryDirectory() as tmp:
        for mode in a.modes:
            modes[mode] = run_mode(mode, heights, a.step, a.trials, tmp)
            s = modes[mode]["summary"]
            print(
                f"{mode:>12}: {modes[mode]['mean_trials_per_height']:.1f} trials per height, "
                f"{modes[mode]['simulations']} simulations; {s['heights']} heights, "
                f"{s['landed']} landed, {s['recontacts']} re-contacts, |e| median "
                f"{100 * s['median_abs_error']:.3f} %, p95 {100 * s['p95_abs_error']:.3f} %, "
                f"worst {100 * s['worst_abs_error']:.3f} % at {s['worst_height']:.4f} m; "
                f"energy's largest fall {100 * s['energy_drop']:.2f} %"
            )
    doc = {
        "bench": "library_dense",
        "python": platform.python_version(),
        "heights": heights,
        "step": a.step,
        "trials": a.trials,
        "wall_time": time.perf_counter() - t0,
        "modes": modes,
    }
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    write_json_atomic(out / "library_dense.json", doc)
    print(f"wrote {out / 'library_dense.json'} in {doc['wall_time']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
