"""Re-contacts: do the wheels strike the ground again between lift-off and landing?

    python bench/recontacts.py [--heights 0.2 0.3 0.4 0.5] [--library docs/reproduction/library.json]
                               [--step 0.0025] [--botp optimize|library|none] [--trials 100]
                               [--storage URL] [--workers 1] [--out bench/results]

For W-JBD, the velocity baseline and BOTP at ``--heights``, and for the library's
interpolated plans (``library.jump_at``) at every ``--step`` across the library's range
(121 heights for 0.20-0.50 m), one jump each: ``recontacts`` and
``recontact_peak_force`` (:func:`wheeljump.metrics.contacts`), the height error, the
energy and whether it landed. BOTP plans are optimized here (``--botp optimize``, the
default settings, a temporary storage unless ``--storage``), or taken from the library's
grid entries at those heights (``--botp library``).

Writes ``recontacts.json`` to ``--out`` and prints a summary (the acceptance: no
re-contact anywhere).
"""

from __future__ import annotations

import argparse
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from wheeljump import botp, library, metrics, planning, plans, pool, robot, sim
from wheeljump.botp._settings import DEFAULT_TRIALS
from wheeljump.files import write_json_atomic

HEIGHTS = (0.2, 0.3, 0.4, 0.5)  # m
LIBRARY = Path(__file__).resolve().parent.parent / "docs" / "reproduction" / "library.json"


def row(method: str, height: float, m: metrics.JumpMetrics, **extra) -> dict:
    return {
        "method": method,
        "height": height,
        "recontacts": m.recontacts,
        "recontact_peak_force": m.recontact_peak_force,
        "height_error": m.height_error,
        "energy": m.energy,
        "landed": m.landed,
        **extra,
    }


def baseline(method: str, height: float) -> dict:
    spec = robot.RobotSpec()
    tr = sim.jump(spec, planning.resolve(spec, height, method))
    return row(method, height, metrics.jump_metrics(tr, height))


def optimized(height: float, trials: int, storage: str) -> dict:
    spec = robot.RobotSpec()
    res = botp.optimize(spec, height, botp.Settings(trials=trials), storage, resume=False, join=True)
    assert res.params is not None and res.metrics is not None
    return row("botp", height, res.metrics, params=res.params.as_dict(), n_trials=res.n_trials)


def grid_plan(path: str, height: float) -> dict:
    spec = robot.RobotSpec()
    lib = library.load(path, spec)
    entry = next(e for e in lib.entries if abs(e.height - height) < 1e-9)
    tr = sim.jump(spec, plans.botp_plan(spec, entry.params))
    return row("botp", height, metrics.jump_metrics(tr, height), params=entry.params.as_dict())


def library_jump(path: str, height: float) -> dict:
    spec = robot.RobotSpec()
    p, _, m = library.jump_at(spec, library.load(path, spec), height)
    return row("library", height, m, takeoff_speed_param=p.takeoff_speed)


def summary(rows: list[dict]) -> dict:
    """Per method: jumps, jumps with a re-contact, the most contacts and the peak force."""
    out = {}
    for method in dict.fromkeys(r["method"] for r in rows):
        rs = [r for r in rows if r["method"] == method]
        bad = [r for r in rs if r["recontacts"] > 0]
        err = np.abs([r["height_error"] for r in rs])
        out[method] = {
            "jumps": len(rs),
            "with_recontact": len(bad),
            "max_recontacts": max(r["recontacts"] for r in rs),
            "max_peak_force": max(r["recontact_peak_force"] for r in rs),
            "median_abs_error": float(np.median(err)),
            "max_abs_error": float(np.max(err)),
            "landed": sum(r["landed"] for r in rs),
        }
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--heights", type=float, nargs="+", default=list(HEIGHTS))
    ap.add_argument("--library", default=str(LIBRARY))
    ap.add_argument("--step", type=float, default=0.0025, help="m between library heights (0: none)")
    ap.add_argument("--botp", choices=("optimize", "library", "none"), default="optimize")
    ap.add_argument("--trials", type=int, default=DEFAULT_TRIALS)
    ap.add_argument("--storage", default=None, help="Optuna storage of the BOTP studies")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", default="bench/results")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        storage = a.storage or f"sqlite:///{tmp}/recontacts.db"
        jobs: list[tuple] = []
        for h in a.heights:
            jobs += [(baseline, ("wjbd", h)), (baseline, ("velocity", h))]
            if a.botp == "optimize":
                jobs.append((optimized, (h, a.trials, storage)))
            elif a.botp == "library":
                jobs.append((grid_plan, (a.library, h)))
        if a.step > 0:
            spec = robot.RobotSpec()
            lo, hi = library.load(a.library, spec).range
            n = int(round((hi - lo) / a.step)) + 1
            jobs += [(library_jump, (a.library, round(lo + i * a.step, 10))) for i in range(n)]
        if a.workers > 1:
            rows = list(pool.imap(_run, [(fn, args) for fn, args in jobs], a.workers))
        else:
            rows = [fn(*args) for fn, args in jobs]
    summ = summary(rows)
    words = sys.argv[1:] if argv is None else argv
    doc = {
        "bench": "recontacts",
        "command": " ".join(["python bench/recontacts.py", *words]),
        "python": platform.python_version(),
        "wall_time": time.perf_counter() - t0,
        "summary": summ,
        "rows": rows,
    }
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    write_json_atomic(out / "recontacts.json", doc)
    for r in rows:
        if r["method"] != "library":
            print(
                f"{r['method']:>8} {r['height']:.3f} m: recontacts {r['recontacts']} "
                f"peak {r['recontact_peak_force']:6.1f} N, error {100 * r['height_error']:+.2f} %, "
                f"energy {r['energy']:.1f} J{'' if r['landed'] else ', NOT LANDED'}"
            )
    bad = [r for r in rows if r["method"] == "library" and r["recontacts"]]
    for r in bad:
        print(
            f" library {r['height']:.4f} m: recontacts {r['recontacts']} "
            f"peak {r['recontact_peak_force']:.1f} N"
        )
    print("method    jumps  with re-contact  max contacts  max peak N  median|e| %  max|e| %  landed")
    for method, s in summ.items():
        print(
            f"{method:<9} {s['jumps']:5d}  {s['with_recontact']:15d}  {s['max_recontacts']:12d}  "
            f"{s['max_peak_force']:10.1f}  {100 * s['median_abs_error']:11.3f}  "
            f"{100 * s['max_abs_error']:8.3f}  {s['landed']:6d}"
        )
    print(f"wrote {out / 'recontacts.json'} in {doc['wall_time']:.0f} s")
    return 0 if all(s["with_recontact"] == 0 for s in summ.values()) else 1


def _run(fn, args):
    return fn(*args)


if __name__ == "__main__":
    sys.exit(main())
