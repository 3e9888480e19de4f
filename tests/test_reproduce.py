"""The reproduction's landing comparison: one BOTP take-off landing hard
(as planned: compliant) and soft (``botp.optimize_landing`` on a small budget), the
constant-force bound ``1 + h/D``, the figure and the table."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from wheeljump import plans, report, reproduce, robot, sim

HEIGHT = 0.30  # m
# The 0.30 m entry of docs/reproduction/library.json (botp.optimize, 34 trials), its take-off
# speed set to the one that clears 0.30 m: it lands on its squat length, 33 mm above the
# robot's shortest safe leg.
TAKEOFF = {
    "profile": "sigmoid",
    "takeoff_speed": 1.934145147653499,
    "squat_length": 0.13289090690946426,
    "tuck_length": 0.11580679745394232,
    "landing_length": 0.13289090690946426,
    "tuck_time": 0.2515560644853669,
    "shape": {"steepness": 12.417097981875324},
}
TRIALS = 4  # of the test's landing study: the warm start and 3 random trials (seed 0)
SOFT_SHARE = 0.7  # the soft peak is at most this share of the hard one (measured: 0.37)
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
LEAST_PNG_BYTES = 20_000  # drawn panels with its legend (measured: 112 kB for 2)


@pytest.fixture(scope="module")
def case():
    spec = robot.RobotSpec()
    p = plans.BotpParams.from_dict(TAKEOFF)
    hard = sim.jump(spec, plans.botp_plan(spec, p))
    row, trs = reproduce.landing_case(spec, HEIGHT, p, hard, trials=TRIALS, seed=0)
    return spec, p, row, trs


def test_the_bound_is_one_plus_h_over_the_stroke_of_the_plan_flown(case):
    spec, p, row, _ = case
    assert reproduce.force_bound_bw(0.3, 0.1) == pytest.approx(4.0, rel=1e-12)  # 0.3 m in 0.1 m: 4 BW
    d_hard = TAKEOFF["landing_length"] - spec.leg.min_length  # 0.1329 - 0.10 m
    assert row.hard_stroke == pytest.approx(d_hard, rel=1e-12)
    assert row.hard_bound_bw == pytest.approx(1.0 + HEIGHT / d_hard, rel=1e-12)  # about 10.1 BW
    assert row.soft_params is not None and row.soft_stroke is not None
    d_soft = row.soft_params.landing_length - spec.leg.min_length
    assert row.soft_stroke == pytest.approx(d_soft, rel=1e-12)
    assert row.soft_bound_bw == pytest.approx(1.0 + HEIGHT / d_soft, rel=1e-12)
    # The take-off is the plan's, only the landing changed.
    assert replace(row.soft_params, landing_length=p.landing_length, landing={}) == p


def test_the_soft_landing_is_softer_and_lands(case):
    _, _, row, _ = case
    assert row.trials == TRIALS
    assert row.hard.landed and row.soft is not None and row.soft.landed
    assert row.soft.landing_bounces == 0
    assert row.soft.landing_peak_force_bw < SOFT_SHARE * row.hard.landing_peak_force_bw
    # The longer stroke lowers the bound too: the hard plan lands on a short leg.
    assert row.soft_bound_bw < row.hard_bound_bw


def test_the_plotted_force_runs_from_touchdown_to_landed_and_peaks_at_the_metric(case):
    _, _, row, trs = case
    for name, m in (("hard", row.hard), ("soft", row.soft)):
        tr = trs[name]
        t_ms, force = reproduce.landing_force_bw(tr)
        assert t_ms[0] == 0.0
        span_ms = 1000.0 * (tr.events["landed"] - tr.events["touchdown"])
        assert t_ms[-1] == pytest.approx(span_ms, abs=1000.0 * tr.timestep + 1e-9)
        assert m is not None and m.settle_time == pytest.approx(span_ms / 1000.0, abs=1e-9)
        assert np.max(force) == pytest.approx(m.landing_peak_force_bw, rel=1e-9)
        # standing again: about its weight (measured 0.80 hard, 1.00 soft: the hard landing's
        # legs still rise back to their length, slowing, when the landing is called done)
        assert force[-1] == pytest.approx(1.0, abs=0.25)


def test_the_figure_is_a_drawn_png_and_names_d(case, tmp_path):
    _, _, row, trs = case
    fig = reproduce.landing_figure([(row, trs), (replace(row, height=0.4), trs)])
    labels = [t.get_text() for ax in fig.axes for t in ax.get_legend().get_texts()]
    assert f"bound {row.hard_bound_bw:.1f} BW (D = {1000 * row.hard_stroke:.0f} mm)" in labels
    assert sum("peak" in label for label in labels) == 4  # 2 panels, hard and soft
    assert "spec.leg.min_length" in fig.get_suptitle()
    out = tmp_path / reproduce.LANDING_FIGURE
    report.save_figure(fig, out)
    data = out.read_bytes()
    assert data.startswith(PNG_SIGNATURE) and len(data) > LEAST_PNG_BYTES


def test_the_table_has_a_row_per_height_and_dashes_a_missing_soft_landing(case):
    _, _, row, _ = case
    lost = replace(row, height=0.4, soft=None, soft_stroke=None, soft_params=None)
    lines = reproduce.landing_table([row, lost])
    assert len(lines) == 2 + 2  # header, rule, one row per height
    cells = [c.strip() for c in lines[2].strip("|").split("|")]
    assert cells[0] == "0.30"
    hard_peak, soft_peak = (float(x) for x in cells[1].split(" / "))
    assert hard_peak == pytest.approx(row.hard.landing_peak_force_bw, abs=0.005)
    assert soft_peak < hard_peak
    assert cells[2] == f"{row.hard_bound_bw:.2f} / {row.soft_bound_bw:.2f}"
    assert cells[3] == f"{1000 * row.hard_stroke:.0f} / {1000 * row.soft_stroke:.0f}"  # D (mm)
    assert cells[4] == f"{1000 * row.hard.landing_stroke:.0f} / {1000 * row.soft.landing_stroke:.0f}"
    lost_cells = [c.strip() for c in lines[3].strip("|").split("|")]
    assert lost_cells[0] == "0.40" and all(c.endswith(" / -") for c in lost_cells[1:])
    caption = reproduce.landing_caption()
    md = reproduce._markdown([], {}, {reproduce.LANDING_FIGURE: caption}, True, 60, 60.0, [row])
    assert lines[2] in md and f"![{caption}]({reproduce.LANDING_FIGURE})" in md
