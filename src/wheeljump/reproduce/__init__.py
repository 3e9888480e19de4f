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

The landing: at the heights of :data:`LANDING_HEIGHTS` among the run's, each
BOTP plan lands as planned (hard: the compliant landing) and with the soft landing
(:class:`~wheeljump.laws.SoftLanding`) ``botp.optimize_landing`` finds for its take-off
(:data:`LANDING_TRIALS` trials, seed :data:`LANDING_SEED`: what ``wheeljump optimize
--landing soft`` does). Both are set against the constant-force bound: stopping the body
that fell from the apex clearance h with a constant leg force over the stroke D (the plan's
landing leg length minus ``spec.leg.min_length``) takes ``M g (1 + h / D)``.

Layout (the public face here, one concept per private module): ``_results`` (:class:`Row`,
:func:`headline`, ``PAPER``), ``_landing`` (:func:`landing_case`, the force bound, the landing
figure and table), ``_figures``, ``_report`` (``report.md`` and ``report.html``) and ``_run``
(:func:`reproduce`).
"""

from ._figures import FIGURE_HEIGHT
from ._landing import (
    LANDING_FIGURE,
    LANDING_HEADROOM,
    LANDING_HEIGHTS,
    LANDING_SEED,
    LANDING_STYLE,
    LANDING_TRIALS,
    Landing,
    force_bound_bw,
    landing_caption,
    landing_case,
    landing_figure,
    landing_force_bw,
    landing_stroke_room,
    landing_table,
)
from ._report import _markdown as _markdown
from ._results import PAPER, Row, headline
from ._run import FULL_HEIGHTS, FULL_TRIALS, QUICK_HEIGHTS, QUICK_TRIALS, reproduce

__all__ = [
    "FIGURE_HEIGHT",
    "FULL_HEIGHTS",
    "FULL_TRIALS",
    "LANDING_FIGURE",
    "LANDING_HEADROOM",
    "LANDING_HEIGHTS",
    "LANDING_SEED",
    "LANDING_STYLE",
    "LANDING_TRIALS",
    "PAPER",
    "QUICK_HEIGHTS",
    "QUICK_TRIALS",
    "Landing",
    "Row",
    "force_bound_bw",
    "headline",
    "landing_caption",
    "landing_case",
    "landing_figure",
    "landing_force_bw",
    "landing_stroke_room",
    "landing_table",
    "reproduce",
]
