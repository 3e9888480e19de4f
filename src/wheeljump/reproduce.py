"""One-command reproduction of the paper's results on our simulator, ours beside theirs.

``reproduce(out_dir, quick)`` runs, on the default robot, the W-JBD baseline and
BOTP (a jump parameter library over the heights, resumable in
``out_dir/studies.db``) and writes into ``out_dir``:

- ``results.json``: one row per height and method, and the headline ratios;
- ``fig_*.png``: the paper's figures (trajectories at 0.3 m, objective against
  trial, optimal take-off speed against height with top-10 error bars, height
  error and energy against height, knee torque through stance and push-off,
  knee angle, the landing's ground force, hard against soft, the afterimage);
- ``report.md`` and a self-contained ``report.html`` (figures embedded).

Headline ratios, defined as the paper's: height error reduction
``1 - mean|e_BOTP| / mean|e_W-JBD|``; energy reduction ``1 - mean(E_BOTP / E_W-JBD)``
(energy: knee work from push-off start to touchdown, push-off and flight); trials
to converge: the mean over heights of ``trials_to_tolerance`` (first trial within
0.5 %) and of the trial that found the answer.

The landing (issue 15): at the heights of :data:`LANDING_HEIGHTS` among the run's, each
BOTP plan lands as planned (hard: the compliant landing) and with the soft landing
(:class:`~wheeljump.laws.SoftLanding`) ``botp.optimize_landing`` finds for its take-off
(:data:`LANDING_TRIALS` trials, seed :data:`LANDING_SEED`: what ``wheeljump optimize
--landing soft`` does). Both are set against the constant-force bound: stopping the body
that fell from the apex clearance h with a constant leg force over the stroke D (the plan's
landing leg length minus ``spec.leg.min_length``) takes ``M g (1 + h / D)``.
"""

from __future__ import annotations

import base64
import html
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from wheeljump import botp, library, metrics, plans, robot, sim
from wheeljump.botp._policy import finished_trials, is_feasible, summarize, trial_result  # a study's trials
from wheeljump.files import write_json_atomic, write_text_atomic
from wheeljump.robot import RobotSpec
from wheeljump.trajectory import LANDING, Trajectory

PAPER = {
    "height_error_reduction": 0.823,
    "energy_reduction": 0.269,
    "trials_to_converge": 40,
    "botp_height_error": 0.002,
}
FULL_HEIGHTS = (0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50)  # m
QUICK_HEIGHTS = (0.20, 0.30, 0.40)  # m
FULL_TRIALS, QUICK_TRIALS = 100, 60
FIGURE_HEIGHT = 0.30  # m, the height of the trajectory, torque and history figures
LANDING_HEIGHTS = (0.20, 0.30, 0.40, 0.50)  # m, the heights of the landing figure and table
LANDING_TRIALS = botp.LANDING_TRIALS  # trials of each soft landing study (the CLI's default)
LANDING_SEED = 0  # of the soft landing studies
LANDING_FIGURE = "fig_landing_force.png"


@dataclass(frozen=True)
class Row:
    height: float
    method: str
    m: metrics.JumpMetrics
    trials: int | None = None  # finished trials of the study (BOTP)
    trial_of_best: int | None = None
    trials_to_tolerance: int | None = None

    def as_dict(self) -> dict[str, Any]:
        return {
            "height": self.height,
            "method": self.method,
            **self.m.as_dict(),
            "trials": self.trials,
            "trial_of_best": self.trial_of_best,
            "trials_to_tolerance": self.trials_to_tolerance,
        }


def landing_stroke_room(spec: RobotSpec, p: plans.BotpParams) -> float:
    """D (m): the plan's landing leg length minus the lowest safe leg length, the stroke a
    landing can stop the body in."""
    return p.landing_length - spec.leg.min_length


def force_bound_bw(height: float, stroke: float) -> float:
    """The least constant leg force (body weights) that stops a body fallen ``height`` m
    within ``stroke`` m: ``M g (h + D) = F D``, so ``F / (M g) = 1 + h / D``."""
    return 1.0 + height / stroke


@dataclass(frozen=True)
class Landing:
    """One height's BOTP take-off landing as planned (hard) and with a soft landing."""

    height: float  # m, desired clearance (the h of the bound)
    hard: metrics.JumpMetrics
    hard_stroke: float  # m, D of the hard plan (:func:`landing_stroke_room`)
    soft: metrics.JumpMetrics | None  # None: no feasible soft landing in the trials
    soft_stroke: float | None  # m, D of the soft plan
    trials: int  # of the soft landing study
    soft_params: plans.BotpParams | None = None

    @property
    def hard_bound_bw(self) -> float:
        return force_bound_bw(self.height, self.hard_stroke)

    @property
    def soft_bound_bw(self) -> float | None:
        return None if self.soft_stroke is None else force_bound_bw(self.height, self.soft_stroke)

    def as_dict(self) -> dict[str, Any]:
        return {
            "height": self.height,
            "hard": self.hard.as_dict(),
            "hard_stroke": self.hard_stroke,
            "hard_bound_bw": self.hard_bound_bw,
            "soft": None if self.soft is None else self.soft.as_dict(),
            "soft_stroke": self.soft_stroke,
            "soft_bound_bw": self.soft_bound_bw,
            "soft_params": None if self.soft_params is None else self.soft_params.as_dict(),
            "trials": self.trials,
        }


def landing_case(
    spec: RobotSpec,
    height: float,
    p: plans.BotpParams,
    hard: Trajectory,
    trials: int = LANDING_TRIALS,
    seed: int = LANDING_SEED,
) -> tuple[Landing, dict[str, Trajectory]]:
    """The hard landing ``hard`` (the trajectory of ``botp_plan(spec, p)``) of the take-off
    ``p`` at ``height`` (m) against its soft landing (``botp.optimize_landing``, ``trials``,
    ``seed``): the :class:`Landing` and the trajectories by name (``hard``, ``soft``)."""
    lr = botp.optimize_landing(spec, height, p, trials, seed=seed)
    trs = {"hard": hard}
    soft_stroke = None
    if lr.params is not None:
        trs["soft"] = sim.jump(spec, plans.botp_plan(spec, lr.params))
        soft_stroke = landing_stroke_room(spec, lr.params)
    row = Landing(
        height,
        metrics.jump_metrics(hard, height),
        landing_stroke_room(spec, p),
        lr.metrics,
        soft_stroke,
        lr.n_trials,
        lr.params,
    )
    return row, trs


def landing_force_bw(tr: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """(time from touchdown in ms, both wheels' vertical ground force in body weights) from
    the touchdown sample (the first of the landing phase) to ``landed`` (or the end)."""
    landing = np.flatnonzero(tr.phase == LANDING)
    if not len(landing) or tr.weight <= 0:
        return np.zeros(0), np.zeros(0)
    i0 = int(landing[0])
    i1 = int(np.searchsorted(tr.time, tr.events["landed"])) + 1 if "landed" in tr.events else len(tr.time)
    t_ms = (tr.time[i0:i1] - tr.time[i0]) * 1000.0
    return t_ms, np.sum(tr.ground_force[i0:i1], axis=1) / tr.weight


LANDING_HEADROOM = 1.35  # the landing figure's y range over its highest line (the legend's room)
LANDING_STYLE = {"hard": ("C0", "hard (compliant)"), "soft": ("C3", "soft (SoftLanding)")}


def landing_caption(trials: int = LANDING_TRIALS, seed: int = LANDING_SEED) -> str:
    return (
        "Vertical ground force through the landing (both wheels, touchdown to landed), hard "
        "against soft landing of each BOTP plan; dashed: the constant-force bound 1 + h/D, with "
        "D = the plan's landing leg length minus the lowest safe leg length (spec.leg.min_length); "
        f"soft landings by botp.optimize_landing, {trials} trials, seed {seed}"
    )


def landing_figure(cases: Sequence[tuple[Landing, dict[str, Trajectory]]]) -> Any:
    """One panel per height: the landing ground force (BW) against the time from touchdown
    (ms), hard and soft, each with its bound ``1 + h/D`` (dashed, D in the legend)."""
    from matplotlib.figure import Figure

    ncols = min(len(cases), 2)
    nrows = math.ceil(len(cases) / ncols)
    fig = Figure(figsize=(6.0 * ncols, 3.6 * nrows + 0.5), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrows, ncols, sharey=True, squeeze=False)).ravel()
    for ax, (row, trs) in zip(axes, cases, strict=False):
        strokes = {"hard": row.hard_stroke, "soft": row.soft_stroke}
        for name, tr in trs.items():
            colour, label = LANDING_STYLE[name]
            t_ms, force = landing_force_bw(tr)
            m = row.hard if name == "hard" else row.soft
            peak = "" if m is None else f", peak {m.landing_peak_force_bw:.1f} BW"
            ax.plot(t_ms, force, colour, lw=1.0, label=f"{label}{peak}")
            d = strokes[name]
            if d is not None:
                bound = force_bound_bw(row.height, d)
                ax.axhline(
                    bound,
                    color=colour,
                    ls="--",
                    lw=0.9,
                    label=f"bound {bound:.1f} BW (D = {1000 * d:.0f} mm)",
                )
        ax.axhline(1.0, color="0.5", lw=0.6, ls=":")
        ax.set_title(f"h = {row.height:.2f} m", fontsize=10, loc="left")
        ax.set_xlabel("time from touchdown (ms)")
        ax.set_ylabel("ground force (body weights)")
        ax.legend(fontsize=7.5, loc="upper right")
    for ax in axes[len(cases) :]:
        ax.set_visible(False)
    top = max(max(line.get_ydata(orig=False).max() for line in ax.get_lines()) for ax in axes[: len(cases)])
    axes[0].set_ylim(0.0, LANDING_HEADROOM * top)  # shared: room above the highest line for the legend
    fig.suptitle(
        "Landing ground force, both wheels; dashed: constant-force bound 1 + h/D,\n"
        "D = landing leg length - spec.leg.min_length of the plan flown; dotted: 1 body weight",
        fontsize=10,
    )
    return fig


def headline(rows: list[Row]) -> dict[str, float | None]:
    w = {r.height: r for r in rows if r.method == "wjbd"}
    b = {r.height: r for r in rows if r.method == "botp"}
    hs = sorted(set(w) & set(b))
    if not hs:
        return {}
    e_w = np.mean([abs(w[h].m.height_error) for h in hs])
    e_b = np.mean([abs(b[h].m.height_error) for h in hs])
    ttt = [b[h].trials_to_tolerance for h in hs]
    return {
        "height_error_reduction": float(1 - e_b / e_w) if e_w > 0 else None,
        "energy_reduction": float(1 - np.mean([b[h].m.energy / w[h].m.energy for h in hs])),
        "pushoff_energy_reduction": float(
            1 - np.mean([b[h].m.pushoff_energy / w[h].m.pushoff_energy for h in hs])
        ),
        "mean_trials_to_tolerance": (
            float(np.mean(np.array([n for n in ttt if n is not None], dtype=float)))
            if None not in ttt
            else None
        ),
        "mean_trial_of_best": float(np.mean(np.array([b[h].trial_of_best for h in hs], dtype=float))),
        "mean_abs_height_error_wjbd": float(e_w),
        "mean_abs_height_error_botp": float(e_b),
    }


def reproduce(
    out_dir: str | Path,
    quick: bool = False,
    workers: int = 1,
    on_progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run everything and write the report (see the module docstring)."""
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


# ---------------------------------------------------------------- figures
def _figures(
    spec: RobotSpec, out: Path, rows: list[Row], trajectories, studies, landings=()
) -> dict[str, str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from wheeljump import report

    figs: dict[str, str] = {}
    hs = sorted(trajectories)
    h0 = min(hs, key=lambda h: abs(h - FIGURE_HEIGHT))
    tr_w, tr_b, entry = trajectories[h0]

    def save(fig, name: str, caption: str) -> None:
        report.save_figure(fig, out / name)
        figs[name] = caption

    def aligned(tr):
        return tr.time - tr.events["push_start"]

    # 1. trajectories at 0.3 m
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    for tr, name, c in ((tr_w, "W-JBD", "C0"), (tr_b, "BOTP", "C3")):
        t = aligned(tr)
        ax.plot(t, tr.wheel_bottom.min(axis=1), c, label=f"{name}: wheel bottom")
        ax.plot(t, tr.body_height, c, ls="--", lw=0.9, label=f"{name}: body")
    ax.axhline(h0, color="k", lw=0.6, ls=":", label=f"asked {h0:.2f} m")
    ax.set(xlabel="time from push-off start (s)", ylabel="height (m)", xlim=(-0.3, 1.2))
    ax.legend(fontsize=8)
    save(fig, "fig_trajectory.png", f"Jump trajectory at {h0:.2f} m, W-JBD and BOTP")
    # 2. objective against trial
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    _, _, hist = summarize(studies[h0])
    j = np.array([r["objective"] for r in hist])
    n = np.arange(1, len(j) + 1)
    ax.semilogy(n, j, ".", color="0.6", label="trial")
    ax.semilogy(n, np.minimum.accumulate(j), "C3", label="best so far")
    ax.set(xlabel="trial", ylabel="objective e² + w E/(Mgh)")
    ax.legend(fontsize=8)
    save(fig, "fig_objective.png", f"BOTP objective against trial at {h0:.2f} m")
    # 3. optimal take-off speed against height, top-10 error bars
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    means, stds = [], []
    for h in hs:
        ok = [t for t in finished_trials(studies[h]) if is_feasible(t)]
        top = sorted(ok, key=lambda t: t.value)[:10]
        v = [trial_result(t)["metrics"]["takeoff_speed"] for t in top]
        means.append(np.mean(v))
        stds.append(np.std(v))
    best_v = [next(r.m.takeoff_speed for r in rows if r.method == "botp" and r.height == h) for h in hs]
    ax.errorbar(hs, means, yerr=stds, fmt="o", capsize=3, label="top-10 trials, mean ± std")
    ax.plot(hs, best_v, "C3x-", label="best plan")
    ax.set(xlabel="desired clearance (m)", ylabel="body take-off speed (m/s)")
    ax.legend(fontsize=8)
    save(fig, "fig_takeoff_speed.png", "Optimal take-off speed against height")
    # 4, 5. height error and energy against height
    for key, ylabel, name, scale in (
        ("height_error", "height error (%)", "fig_error.png", 100),
        ("energy", "knee energy (J)", "fig_energy.png", 1),
    ):
        fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
        for method, label, c in (("wjbd", "W-JBD", "C0"), ("botp", "BOTP", "C3")):
            rs = [r for r in rows if r.method == method]
            ax.plot(
                [r.height for r in rs], [scale * getattr(r.m, key) for r in rs], "o-", color=c, label=label
            )
        if key == "energy":
            for method, label, c in (("wjbd", "W-JBD", "C0"), ("botp", "BOTP", "C3")):
                rs = [r for r in rows if r.method == method]
                ax.plot(
                    [r.height for r in rs],
                    [r.m.pushoff_energy for r in rs],
                    "s--",
                    color=c,
                    alpha=0.6,
                    label=f"{label} push-off only",
                )
        else:
            ax.axhline(0, color="k", lw=0.6)
        ax.set(xlabel="desired clearance (m)", ylabel=ylabel)
        ax.legend(fontsize=8)
        save(fig, name, f"{ylabel.split(' (')[0].capitalize()} against height")
    # 6, 7. knee torque and knee angle through stance and push-off
    for name, ylabel, series in (
        ("fig_knee_torque.png", "knee torque (N·m)", lambda tr: tr.knee_torque[:, 0]),
        ("fig_knee_angle.png", "knee angle alpha (rad)", lambda tr: np.pi - tr.knee_angle[:, 0]),
    ):
        fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
        for tr, label, c in ((tr_w, "W-JBD", "C0"), (tr_b, "BOTP", "C3")):
            t = aligned(tr)
            ax.plot(t, series(tr), c, label=label)
            lift = tr.events["liftoff"] - tr.events["push_start"]
            ax.axvspan(0, lift, color=c, alpha=0.08)
            ax.axvline(lift, color=c, lw=0.6, ls=":")
        ax.set(xlabel="time from push-off start (s); shaded: take-off phase", ylabel=ylabel, xlim=(-0.6, 0.6))
        ax.legend(fontsize=8)
        save(fig, name, f"{ylabel.split(' (')[0].capitalize()} through stance and push-off at {h0:.2f} m")
    # 8. the landing's ground force, hard against soft
    if landings:
        save(landing_figure(landings), LANDING_FIGURE, landing_caption())
    # 9. afterimage
    try:
        from wheeljump import render

        render.render_afterimage(
            spec,
            plans.botp_plan(spec, entry.params),
            None,
            out / "fig_afterimage.png",
            width=1200,
            height=600,
        )
        figs["fig_afterimage.png"] = f"Afterimage of the BOTP jump to {h0:.2f} m"
    except Exception as exc:  # noqa: BLE001 -- no OpenGL: the report says so, the rest stands
        figs["fig_afterimage.png"] = f"(not rendered: {exc})"
    return figs


# ---------------------------------------------------------------- reports
def _pct(x: float | None) -> str:
    if x is None or not math.isfinite(x):
        return "-"
    return f"{100 * x:.1f} %" if abs(x) >= 0.01 else f"{100 * x:.3f} %"


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.1f}"


def _pair(hard: float, soft: float | None, fmt: str) -> str:
    """``hard / soft`` in ``fmt``; ``-`` for a missing soft value."""
    return f"{hard:{fmt}} / {'-' if soft is None else format(soft, fmt)}"


def landing_table(landings: Sequence[Landing]) -> list[str]:
    """The markdown rows of the landing comparison, one per height (hard / soft)."""
    lines = [
        "| height (m) | peak force, hard / soft (BW) | bound 1 + h/D, hard / soft (BW) | "
        "D, hard / soft (mm) | stroke used, hard / soft (mm) | bounces | "
        "landing torque step (N·m/ms) | settle (s) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in landings:

        def soft(key: str, r: Landing = r) -> float | None:
            return None if r.soft is None else getattr(r.soft, key)

        d_soft = None if r.soft_stroke is None else 1000 * r.soft_stroke
        used_soft = None if r.soft is None else 1000 * r.soft.landing_stroke
        lines.append(
            f"| {r.height:.2f} | "
            f"{_pair(r.hard.landing_peak_force_bw, soft('landing_peak_force_bw'), '.2f')} | "
            f"{_pair(r.hard_bound_bw, r.soft_bound_bw, '.2f')} | "
            f"{_pair(1000 * r.hard_stroke, d_soft, '.0f')} | "
            f"{_pair(1000 * r.hard.landing_stroke, used_soft, '.0f')} | "
            f"{_pair(r.hard.landing_bounces, soft('landing_bounces'), 'd')} | "
            f"{_pair(r.hard.landing_torque_step, soft('landing_torque_step'), '.2f')} | "
            f"{_pair(r.hard.settle_time, soft('settle_time'), '.2f')} |"
        )
    return lines


def _markdown(
    rows: list[Row],
    head: dict,
    figures: dict[str, str],
    quick: bool,
    trials: int,
    wall: float,
    landings: Sequence[Landing] = (),
) -> str:
    lines = [
        "# wheeljump: the paper's results on our simulator",
        "",
        f"{'Quick' if quick else 'Full'} run ({trials} trials per height), "
        f"{wall / 60:.1f} min, default robot. Command: "
        f"`wheeljump reproduce{' --quick' if quick else ''}`.",
        "",
        "| height (m) | method | achieved (m) | error | energy (J) | push-off (J) | "
        "peak torque (N·m) | max step (N·m/ms) | landed | trials | best at | to 0.5 % |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        m = r.m
        lines.append(
            f"| {r.height:.2f} | {'W-JBD' if r.method == 'wjbd' else 'BOTP'} | "
            f"{m.wheel_clearance:.4f} | {100 * m.height_error:+.3f} % | {m.energy:.1f} | "
            f"{m.pushoff_energy:.1f} | {m.peak_knee_torque:.1f} | {m.max_torque_step:.2f} | "
            f"{m.landed} | {r.trials or '-'} | {r.trial_of_best or '-'} | "
            f"{r.trials_to_tolerance or '-'} |"
        )
    lines += [
        "",
        "| headline | ours | paper |",
        "|---|---|---|",
        f"| height error reduction (W-JBD -> BOTP) | "
        f"{_pct(head.get('height_error_reduction'))} | "
        f"{_pct(PAPER['height_error_reduction'])} |",
        f"| energy reduction (push-off and flight) | {_pct(head.get('energy_reduction'))} | "
        f"{_pct(PAPER['energy_reduction'])} |",
        f"| energy reduction (push-off only) | {_pct(head.get('pushoff_energy_reduction'))} | - |",
        f"| mean BOTP height error | {_pct(head.get('mean_abs_height_error_botp'))} | "
        f"{_pct(PAPER['botp_height_error'])} |",
        f"| trials to converge (mean first trial within 0.5 %) | "
        f"{_num(head.get('mean_trials_to_tolerance'))} | about {PAPER['trials_to_converge']} |",
        f"| trial that found the answer (mean) | {_num(head.get('mean_trial_of_best'))} | - |",
        "",
        "Energies are the knee motors' positive work from push-off start to "
        "touchdown. W-JBD keeps the original's flight law (stiff knee PD) and its torque "
        "step; BOTP plans are smooth (knee commands within 1.5 N·m/ms) and search the "
        "flight tuck too: the push-off-only row shows how much of the saving is in the "
        "push-off and how much in the flight.",
        "",
    ]
    if landings:
        lines += [
            "The landing of each BOTP plan, hard (the compliant landing the plan flies) "
            "against soft (laws.SoftLanding, found by botp.optimize_landing for its take-off, "
            f"{landings[0].trials} trials, seed {LANDING_SEED}); the bound is the constant leg "
            "force that stops the body fallen h within D, the plan's landing leg length minus "
            "spec.leg.min_length. The stroke used is the leg's compression after touchdown "
            "(metrics.landing_stroke): where the compliant knees compress the leg further than "
            "D, past min_length, a hard peak can lie below its bound.",
            "",
            *landing_table(landings),
            "",
        ]
    for name, caption in figures.items():
        lines += [f"## {caption}", "", f"![{caption}]({name})", ""]
    return "\n".join(lines)


def _html(md: str, out: Path, figures: dict[str, str]) -> str:
    """A self-contained page: the markdown's tables as HTML, the figures inlined."""
    body, in_table = [], False
    for line in md.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if set("".join(cells)) <= set("-"):
                continue
            if not in_table:
                body.append("<table>")
                in_table = True
                body.append("<tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cells) + "</tr>")
                continue
            body.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
            continue
        if in_table:
            body.append("</table>")
            in_table = False
        if line.startswith("# "):
            body.append(f"<h1>{html.escape(line[2:])}</h1>")
        elif line.startswith("## "):
            body.append(f"<h2>{html.escape(line[3:])}</h2>")
        elif line.startswith("!["):
            name = line[line.index("(") + 1 : -1]
            f = out / name
            if f.is_file():
                data = base64.b64encode(f.read_bytes()).decode()
                body.append(
                    f'<img alt="{html.escape(figures.get(name, name))}" src="data:image/png;base64,{data}">'
                )
        elif line:
            body.append(f"<p>{html.escape(line).replace('`', '')}</p>")
    if in_table:
        body.append("</table>")
    style = (
        "body{font-family:sans-serif;max-width:1000px;margin:2em auto}"
        "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #ccc;"
        "padding:3px 6px;text-align:right}img{max-width:100%}"
    )
    return (
        f"<!doctype html><html><head><meta charset='utf-8'><title>wheeljump reproduction"
        f"</title><style>{style}</style></head><body>{''.join(body)}</body></html>\n"
    )
