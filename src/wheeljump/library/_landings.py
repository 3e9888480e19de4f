"""Soft landings for a library's entries: one landing study per grid height, for its take-off."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from wheeljump import botp, plans
from wheeljump.robot import RobotSpec

from ._build import continuation_order
from ._entries import Library, save

LANDING_SPAN = 0.5  # share of the way to each neighbouring grid height a landing must land from too
TAKEOFF_TOLERANCE = 1e-9  # |height error| change a soft landing may make (its law acts after the apex)


@dataclass(frozen=True)
class LandingReport:
    """What :func:`build_landings` did: entries with a soft landing (of them, kept from the
    previous file), left hard (no feasible soft landing), and the episodes it simulated."""

    soft: int
    kept: int
    hard: int
    simulations: int


def _takeoff(p: plans.BotpParams) -> plans.BotpParams:
    """``p`` landing hard, as a library's take-off studies leave it."""
    return replace(p, landing_length=p.squat_length, landing={})


def build_landings(
    spec: RobotSpec,
    lib: Library,
    trials: int = botp.LANDING_TRIALS,
    seed: int = 0,
    previous: Library | None = None,
    out: str | Path | None = None,
    continuation: bool = True,
    span: float = LANDING_SPAN,
) -> tuple[Library, LandingReport]:
    """``lib`` with a soft landing per entry (``botp.optimize_landing`` of ``trials`` for its
    take-off, ``seed``): where one is feasible the entry's params and metrics become the soft
    plan's (the take-off is the same: its height error is checked within
    :data:`TAKEOFF_TOLERANCE`), else the entry stays hard. An entry already searched, in
    ``lib`` or in ``previous`` with the same take-off (a resumed build), is kept, not redone.

    With ``continuation`` the heights go from the top down (:func:`continuation_order`) and
    each landing study tries its neighbour's soft landing first. Each landing must also
    land the library's (interpolated, calibrated) take-offs ``span`` of the way to the
    neighbouring grid heights (``takeoffs`` of ``botp.optimize_landing``; 0: only its own),
    so the interpolated landings between two grid heights blend two landings that both
    land there. ``lib.simulations`` gains every entry's landing simulations; ``out``, when
    given, is rewritten after every height.
    """
    searched = {e.height: e for e in lib.entries if e.landing_simulations}
    for e in previous.entries if previous is not None else ():
        mine = next((m for m in lib.entries if abs(m.height - e.height) < 1e-9), None)
        if (
            e.landing_simulations
            and mine is not None
            and mine.height not in searched
            and _takeoff(e.params) == mine.params
            and e.speed_ratio == mine.speed_ratio
        ):
            searched[mine.height] = replace(
                mine, params=e.params, metrics=e.metrics, landing_simulations=e.landing_simulations
            )
    kept = len(searched)
    done = dict(searched)
    by_height = {e.height: e for e in lib.entries}
    order = continuation_order(lib.heights) if continuation else [(h, None) for h in lib.heights]
    n = 0

    def library_now() -> Library:
        entries = tuple(done.get(e.height, e) for e in lib.entries)
        before = sum(e.landing_simulations for e in lib.entries)
        return replace(
            lib,
            entries=entries,
            simulations=lib.simulations - before + sum(e.landing_simulations for e in entries),
        )

    for h, nb in order:
        if h in done:
            continue
        e = by_height[h]
        neighbour = done.get(nb) if nb is not None else None
        start = (
            neighbour.params if neighbour is not None and continuation and neighbour.params.landing else None
        )
        i = lib.heights.index(h)
        around = [round(h + span * (o - h), 10) for o in lib.heights[max(i - 1, 0) : i + 2] if o != h]
        takeoffs = [(m, _takeoff(lib.params_at(spec, m))) for m in around] if span else []
        res = botp.optimize_landing(
            spec, h, _takeoff(e.params), trials, seed=seed, start=start, takeoffs=takeoffs
        )
        n_sims = res.n_trials * (1 + len(takeoffs))
        n += n_sims
        same = res.metrics is not None and (
            abs(res.metrics.height_error - e.metrics["height_error"]) <= TAKEOFF_TOLERANCE
        )  # else not this entry's take-off: it stays hard
        if res.params is not None and res.metrics is not None and same:
            done[h] = replace(e, params=res.params, metrics=res.metrics.as_dict(), landing_simulations=n_sims)
        else:
            done[h] = replace(e, params=_takeoff(e.params), landing_simulations=n_sims)
        if out is not None:
            save(out, library_now())
    new = library_now()
    soft = sum(bool(e.params.landing) for e in new.entries)
    return new, LandingReport(soft, kept, len(new.entries) - soft, n)
