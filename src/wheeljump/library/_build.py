"""Building a library: a BOTP study per grid height, continued from the neighbour above and
kept near its posture; the calibration when every height is done.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from wheeljump import botp, plans, pool, reach
from wheeljump.botp._policy import finished_trials, is_feasible, trial_result  # a study's trials
from wheeljump.botp._settings import SPEED_BAND
from wheeljump.botp._space import search_space
from wheeljump.robot import RobotSpec

from ._calibrate import calibrate
from ._entries import Entry, Library, model_speed, save

KEEP_POSTURE_GAIN = 0.02  # relative objective a posture farther from the neighbour's must gain


def continuation_order(heights: list[float]) -> list[tuple[float, float | None]]:
    """(height, neighbour) pairs: the highest grid height first (no neighbour), then each
    lower one after the neighbour above it that it continues from. The top is searched
    on its own because its plan is the hardest (the most push torque left at lift-off)."""
    hs = sorted(heights, reverse=True)
    return [(h, hs[i - 1] if i else None) for i, h in enumerate(hs)]


def searched_values(e: Entry) -> dict[str, float]:
    """The neighbour's optimum in the search's coordinates (its speed ratio to the model)."""
    p = e.params
    ratio = min(max(e.speed_ratio - 1.0, -SPEED_BAND), SPEED_BAND)
    return {
        "speed_ratio": ratio,
        **p.shape,
        "squat_length": p.squat_length,
        "tuck_length": p.tuck_length,
        "tuck_time": p.tuck_time,
    }


def posture_distance(space: dict[str, tuple[float, float]], a: dict, b: dict) -> float:
    """Squared distance of two plans' posture and shape, each in units of its search range."""
    keys = [k for k in space if k not in ("speed_ratio", "takeoff_speed")]
    return sum(((a[k] - b[k]) / (space[k][1] - space[k][0])) ** 2 for k in keys)


def _flat(params: dict[str, Any]) -> dict[str, float]:
    return {**params["shape"], **{k: v for k, v in params.items() if k != "shape"}}


def keep_posture(trials, neighbour: Entry, space: dict[str, tuple[float, float]], tolerance: float):
    """The answer of a continued study: among its feasible trials within ``tolerance`` of the
    height whose objective is within :data:`KEEP_POSTURE_GAIN` of the least, the one
    closest in posture and shape to ``neighbour``'s (None if none is within tolerance)."""
    ok = [
        t
        for t in finished_trials(trials)
        if is_feasible(t) and abs(trial_result(t)["metrics"]["height_error"]) <= tolerance
    ]
    if not ok:
        return None
    least = min(t.value for t in ok)
    near = [t for t in ok if t.value <= least + KEEP_POSTURE_GAIN * abs(least)]
    mine = _flat(neighbour.params.as_dict())
    return min(
        near,
        key=lambda t: (posture_distance(space, _flat(trial_result(t)["params"]), mine), t.number),
    )


def _entry(spec: RobotSpec, height: float, res: botp.Result, trial=None) -> Entry:
    if trial is None:
        p, m = res.params, res.metrics
        assert p is not None and m is not None, "only a study with an answer makes an entry"
        stored = m.as_dict()
    else:
        result = trial_result(trial)
        p, stored = plans.BotpParams.from_dict(result["params"]), dict(result["metrics"])
    return Entry(height, p, p.takeoff_speed / model_speed(spec, height, p), stored, res.study, res.n_trials)


@dataclass
class BuildProgress:
    heights_done: int
    heights: int
    trials_done: int
    trials: int


def build(
    spec: RobotSpec,
    heights: list[float],
    settings: botp.Settings,
    storage_url: str,
    out: str | Path,
    workers: int = 1,
    on_progress: Callable[[BuildProgress], None] | None = None,
    continuation: bool = True,
) -> tuple[Library, bool]:
    """BOTP per height (resuming stored studies), ``workers`` processes on each height's
    study; the library file is rewritten after every finished height.

    With ``continuation`` the heights are optimized in :func:`continuation_order`: each
    study starts from its neighbour's optimum (enqueued first, then the usual warm start),
    and its answer is the plan closest in posture to the neighbour's unless a farther one
    gains more than :data:`KEEP_POSTURE_GAIN` (:func:`keep_posture`). Without, each height
    is searched on its own (the paper's setting).

    Returns (library, interrupted); ``library.simulations`` counts the episodes simulated
    for it (the studies' trials, one replay per height, the calibration).
    """
    import optuna

    for h in heights:
        reach.check_height(spec, h)
    settings.check()
    pool.check_workers(workers)
    storage = botp.open_storage(storage_url)
    space = search_space(spec, settings.profile, settings.narrowed)
    order = continuation_order(heights) if continuation else [(h, None) for h in sorted(heights)]
    names = {h: botp.study_name(spec, h, settings.profile) for h in heights}
    done: dict[float, Entry] = {}
    interrupted = False

    def report() -> None:
        if on_progress is None:
            return
        n = 0
        for name in names.values():
            try:
                trials = optuna.load_study(study_name=name, storage=storage).get_trials(deepcopy=False)
            except KeyError:  # not created yet
                continue
            n += min(settings.trials, len(finished_trials(trials)))
        on_progress(BuildProgress(len(done), len(heights), n, settings.trials * len(heights)))

    def library_now(calibration=(), simulations: int = 0) -> Library:
        entries = tuple(sorted(done.values(), key=lambda e: e.height))
        return Library(spec.hash(), settings.profile, entries, tuple(calibration), simulations)

    with pool.StopFlag() as flag:
        for h, nb in order:
            if flag.set:
                interrupted = True
                break
            neighbour = done.get(nb) if nb is not None else None
            if neighbour is not None and abs(neighbour.metrics["height_error"]) > settings.tolerance:
                neighbour = None  # a plan that missed its own height is no start for the next
            first = (searched_values(neighbour),) if neighbour is not None and settings.narrowed else ()
            botp.prepare(spec, h, settings, storage_url, names[h], False, workers, join=True, first=first)
            res = botp.run(spec, h, settings, storage_url, names[h], workers, on_trial=lambda _p: report())
            interrupted |= res.interrupted
            if res.params is None or res.interrupted:
                break
            trial = None
            if neighbour is not None:
                trials = optuna.load_study(study_name=names[h], storage=storage).get_trials(deepcopy=False)
                trial = keep_posture(trials, neighbour, space, settings.tolerance)
            done[h] = _entry(spec, h, res, trial)
            save(out, library_now())
            report()
        interrupted |= flag.set
    lib = library_now()
    if not interrupted and len(lib.entries) == len(heights):
        simulations = sum(e.n_trials + 1 for e in lib.entries)  # the trials and one replay each
        if len(lib.entries) >= 2:
            lib, n_calibration = calibrate(spec, lib)
            simulations += n_calibration
        lib = replace(lib, simulations=simulations)
        save(out, lib)
    return lib, interrupted
