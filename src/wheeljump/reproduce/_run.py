"""The driver: the runs, the figures, ``results.json`` and the report, in one call."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from wheeljump import botp, library, metrics, plans, robot, sim
from wheeljump.botp._policy import summarize  # a study's trials
from wheeljump.files import write_json_atomic, write_text_atomic

from ._figures import _figures
from ._landing import LANDING_HEIGHTS, LANDING_TRIALS, landing_case
from ._report import _html, _markdown
from ._results import PAPER, Row, headline

FULL_HEIGHTS = (0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50)  # m
QUICK_HEIGHTS = (0.20, 0.30, 0.40)  # m
FULL_TRIALS, QUICK_TRIALS = 100, 60


def reproduce(
    out_dir: str | Path,
    quick: bool = False,
    workers: int = 1,
    on_progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run everything and write the report (see :mod:`wheeljump.reproduce`)."""
    t0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    say = on_progress or (lambda _msg: None)
    spec = robot.RobotSpec()
    heights = list(QUICK_HEIGHTS if quick else FULL_HEIGHTS)
    trials = QUICK_TRIALS if quick else FULL_TRIALS
    storage = f"sqlite:///{(out / 'studies.db').resolve()}"
    settings = botp.Settings(trials=trials)
    say(f"BOTP library over {heights} m, {trials} trials each")
    # Independent studies, as the paper's: its "trials to converge" is of one study from scratch.
    lib, interrupted = library.build(
        spec, heights, settings, storage, out / "library.json", workers, continuation=False
    )
    if interrupted:
        return {"interrupted": True, "out": str(out)}
    rows: list[Row] = []
    trajectories = {}
    studies = _studies(storage, lib)
    for h in heights:
        say(f"W-JBD and BOTP replays at {h:.2f} m")
        tr_w = sim.jump(spec, plans.wjbd_plan(spec, h))
        rows.append(Row(h, "wjbd", metrics.jump_metrics(tr_w, h)))
        entry = next(e for e in lib.entries if abs(e.height - h) < 1e-9)
        tr_b = sim.jump(spec, plans.botp_plan(spec, entry.params))
        of_best, to_tol, _ = summarize(studies[h])
        rows.append(Row(h, "botp", metrics.jump_metrics(tr_b, h), entry.n_trials, of_best, to_tol))
        trajectories[h] = (tr_w, tr_b, entry)
    head = headline(rows)
    cases = []
    for h in (h for h in heights if any(abs(h - x) < 1e-9 for x in LANDING_HEIGHTS)):
        say(f"soft landing at {h:.2f} m ({LANDING_TRIALS} trials)")
        _, tr_b, entry = trajectories[h]
        cases.append(landing_case(spec, h, entry.params, tr_b))
    say("figures")
    figures = _figures(spec, out, rows, trajectories, studies, cases)
    wall = time.perf_counter() - t0
    result = {
        "quick": quick,
        "heights": heights,
        "trials": trials,
        "wall_time_s": wall,
        "rows": [r.as_dict() for r in rows],
        "headline": head,
        "paper": PAPER,
        "figures": figures,
        "landing": [row.as_dict() for row, _ in cases],
    }
    write_json_atomic(out / "results.json", result)
    md = _markdown(rows, head, figures, quick, trials, wall, [row for row, _ in cases])
    write_text_atomic(out / "report.md", md)
    write_text_atomic(out / "report.html", _html(md, out, figures))
    return result


def _studies(storage_url: str, lib: library.Library) -> dict[float, list]:
    import optuna

    storage = botp.open_storage(storage_url)
    return {
        e.height: optuna.load_study(study_name=e.study, storage=storage).get_trials() for e in lib.entries
    }
