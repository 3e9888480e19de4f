"""The report's figures (the paper's, and the landing's ground force)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wheeljump import plans
from wheeljump.botp._policy import finished_trials, is_feasible, summarize, trial_result  # a study's trials
from wheeljump.robot import RobotSpec

from ._landing import LANDING_FIGURE, landing_caption, landing_figure
from ._results import Row

FIGURE_HEIGHT = 0.30  # m, the height of the trajectory, torque and history figures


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
